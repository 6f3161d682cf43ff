#include "sinterdem/generate/container.hpp"

#include <algorithm>
#include <cmath>

#include "sinterdem/core/error.hpp"

namespace sdem::generation {

[[noreturn]] void fail(const Case& c, const std::string& key, const std::string& message) {
    throw InputError(input_error_message(c.path, c.line_of(key), key, message));
}

std::optional<Container> find_die(const Case& c) {
    Container k;
    for (std::size_t w = 0; w < c.walls.size(); ++w)
        if (c.walls[w].type == WallConfig::Type::Cylinder) {
            k.cylinder = static_cast<int>(w);
            break;
        }
    if (k.cylinder < 0) return std::nullopt;
    const WallConfig& cyl = c.walls[k.cylinder];
    const Vec3 a = cyl.axis;
    for (std::size_t w = 0; w < c.walls.size(); ++w) {
        const WallConfig& p = c.walls[w];
        if (p.type != WallConfig::Type::Plane) continue;
        const double cs = dot(p.normal, a);
        if (cs > 1.0 - 1e-9 && k.lower < 0) k.lower = static_cast<int>(w);
        if (cs < -1.0 + 1e-9 && k.upper < 0) k.upper = static_cast<int>(w);
    }
    if (k.lower < 0 || k.upper < 0) return std::nullopt;
    k.die = true;
    k.radius = cyl.radius;
    k.origin = cyl.point + dot(c.walls[k.lower].point - cyl.point, a) * a;
    // e[0]: the global axis least aligned with the die axis, made perpendicular to it.
    const double ax[3] = {std::abs(a.x), std::abs(a.y), std::abs(a.z)};
    const int m = ax[0] <= ax[1] && ax[0] <= ax[2] ? 0 : (ax[1] <= ax[2] ? 1 : 2);
    Vec3 ref{};
    ref[m] = 1.0;
    Vec3 e0 = ref - dot(ref, a) * a;
    e0 = (1.0 / norm(e0)) * e0;
    k.e = {e0, cross(a, e0), a};
    k.height = dot(c.walls[k.upper].point - k.origin, a);
    return k;
}

Container box_container(const Case& c) {
    Container k;
    k.die = false;
    k.origin = c.domain.min;
    k.length = c.domain.max - c.domain.min;
    return k;
}

int slab_count(std::size_t n) {
    return std::clamp(static_cast<int>(std::lround(std::cbrt(static_cast<double>(n) / 40.0))), 2, 5);
}

}  // namespace sdem::generation
