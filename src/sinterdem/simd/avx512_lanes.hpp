// Eight doubles as one lane type (lanes.hpp) for the AVX-512 kernels: Lanes over __m512d and its
// mask LaneMask over __mmask8, so that a lane-generic template (contact/geometry.hpp,
// contact/frictional_law.hpp) evaluates eight contacts per instruction from registers. Every
// operation is the IEEE operation of the scalar operator it stands for, lane by lane: the
// comparisons take the predicates of C++'s (ordered, != unordered), unary - flips the sign bit,
// select blends, and nothing fuses a multiply with an add.
//
// Only files built for AVX-512 include this (as avx512.hpp); internal linkage, as there.
#pragma once

#include "sinterdem/simd/avx512.hpp"
#include "sinterdem/simd/lanes.hpp"

namespace sdem::simd::avx512 {
namespace {

struct LaneMask {
    __mmask8 m;
};

inline LaneMask operator!(LaneMask a) {
    return {static_cast<__mmask8>(~a.m)};
}
inline LaneMask operator&(LaneMask a, LaneMask b) {
    return {static_cast<__mmask8>(a.m & b.m)};
}
inline LaneMask operator|(LaneMask a, LaneMask b) {
    return {static_cast<__mmask8>(a.m | b.m)};
}

struct Lanes {
    __m512d v;
    Lanes() = default;
    explicit Lanes(__m512d x) : v(x) {}
    explicit Lanes(double x) : v(_mm512_set1_pd(x)) {}
};

inline Lanes load(const double* p) {  // eight doubles at p, 64-byte aligned
    return Lanes(_mm512_load_pd(p));
}

inline Lanes operator+(Lanes a, Lanes b) {
    return Lanes(_mm512_add_pd(a.v, b.v));
}
inline Lanes operator-(Lanes a, Lanes b) {
    return Lanes(_mm512_sub_pd(a.v, b.v));
}
inline Lanes operator*(Lanes a, Lanes b) {
    return Lanes(_mm512_mul_pd(a.v, b.v));
}
inline Lanes operator/(Lanes a, Lanes b) {
    return Lanes(_mm512_div_pd(a.v, b.v));
}
inline Lanes operator+(double a, Lanes b) {
    return Lanes(a) + b;
}
inline Lanes operator-(double a, Lanes b) {
    return Lanes(a) - b;
}
inline Lanes operator*(double a, Lanes b) {
    return Lanes(a) * b;
}
inline Lanes operator/(double a, Lanes b) {
    return Lanes(a) / b;
}
inline Lanes operator-(Lanes a) {
    return Lanes(_mm512_xor_pd(a.v, _mm512_set1_pd(-0.0)));
}

inline LaneMask operator<(Lanes a, Lanes b) {
    return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_LT_OQ)};
}
inline LaneMask operator>(Lanes a, Lanes b) {
    return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_GT_OQ)};
}
inline LaneMask operator<=(Lanes a, Lanes b) {
    return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_LE_OQ)};
}
inline LaneMask operator>=(Lanes a, Lanes b) {
    return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_GE_OQ)};
}
inline LaneMask operator==(Lanes a, Lanes b) {
    return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_EQ_OQ)};
}
inline LaneMask operator!=(Lanes a, Lanes b) {
    return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_NEQ_UQ)};
}
inline LaneMask operator<(Lanes a, double b) {
    return a < Lanes(b);
}
inline LaneMask operator>(Lanes a, double b) {
    return a > Lanes(b);
}
inline LaneMask operator<=(Lanes a, double b) {
    return a <= Lanes(b);
}
inline LaneMask operator>=(Lanes a, double b) {
    return a >= Lanes(b);
}
inline LaneMask operator==(Lanes a, double b) {
    return a == Lanes(b);
}
inline LaneMask operator!=(Lanes a, double b) {
    return a != Lanes(b);
}

inline Lanes sqrt(Lanes a) {
    return Lanes(_mm512_sqrt_pd(a.v));
}
// m ? a : b in every lane.
inline Lanes select(LaneMask m, Lanes a, Lanes b) {
    return Lanes(_mm512_mask_blend_pd(m.m, b.v, a.v));
}

}  // namespace
}  // namespace sdem::simd::avx512
