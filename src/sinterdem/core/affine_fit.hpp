// Least-squares affine fit y ≈ ȳ + G (x − x̄) over weighted points (x_k, y_k, w_k):
//   x̄ = Σ w x / Σ w,  ȳ = Σ w y / Σ w,
//   G = [Σ w (y − ȳ)(x − x̄)^T] [Σ w (x − x̄)(x − x̄)^T]^-1,
// the central moments taken as the raw ones minus (Σ w) ȳ x̄^T and (Σ w) x̄ x̄^T. The sums are
// deterministic (core/deterministic_sum.hpp); a singular second moment gives G = 0
// (inverse_or_zero). Callers pass x about a reference point of their own (one of the points),
// which keeps the sums well conditioned.
#pragma once

#include <cstddef>

#include "sinterdem/core/deterministic_sum.hpp"
#include "sinterdem/core/vec3.hpp"

namespace sdem {

struct AffinePoint {
    double weight = 1.0;
    Vec3 x{}, y{};
};

struct AffineFit {
    double weight = 0.0;  // Σ w
    Vec3 x_mean{}, y_mean{};
    Mat3 gradient{};  // G
};

// point(k) -> AffinePoint for k in [0, n).
template <class F>
AffineFit fit_affine(std::size_t n, F&& point) {
    struct Moments {
        double w = 0.0;
        Vec3 wx{}, wy{};
        Mat3 wxx{}, wyx{};
        Moments& operator+=(const Moments& o) {
            w += o.w;
            wx += o.wx;
            wy += o.wy;
            wxx += o.wxx;
            wyx += o.wyx;
            return *this;
        }
    };
    const Moments s = deterministic_sum<Moments>(n, [&](std::size_t k) {
        const AffinePoint p = point(k);
        Moments r;
        r.w = p.weight;
        r.wx = p.weight * p.x;
        r.wy = p.weight * p.y;
        add_outer(r.wxx, p.weight * p.x, p.x);
        add_outer(r.wyx, p.weight * p.y, p.x);
        return r;
    });
    AffineFit fit;
    fit.weight = s.w;
    fit.x_mean = (1.0 / s.w) * s.wx;
    fit.y_mean = (1.0 / s.w) * s.wy;
    Mat3 cxx = s.wxx, cyx = s.wyx;
    cxx += outer(-s.w * fit.x_mean, fit.x_mean);  // central moments
    cyx += outer(-s.w * fit.y_mean, fit.x_mean);
    fit.gradient = cyx * inverse_or_zero(cxx);
    return fit;
}

}  // namespace sdem
