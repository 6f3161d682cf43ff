// The container a specimen is generated in (a die or the periodic box of a case) and the geometry
// the generation steps share.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>

#include "sinterdem/core/constants.hpp"
#include "sinterdem/core/vec3.hpp"
#include "sinterdem/io/case.hpp"

namespace sdem::generation {

inline double sphere_volume(double r) {
    return 4.0 / 3.0 * kPi * r * r * r;
}

// An input error of case C at KEY.
[[noreturn]] void fail(const Case& c, const std::string& key, const std::string& message);

// The container in a local frame: a die has e[2] along the cylinder axis, the origin on the
// axis in the lower plane, local coordinates (u, v, s) with s in [0, height]; a box has the
// global axes and the origin at domain.min.
struct Container {
    bool die = true;
    Vec3 origin{};
    std::array<Vec3, 3> e{Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}};
    double radius = 0.0, height = 0.0;
    Vec3 length{};  // box edge lengths
    int cylinder = -1, lower = -1, upper = -1;

    Vec3 to_local(const Vec3& x) const {
        const Vec3 d = x - origin;
        return {dot(d, e[0]), dot(d, e[1]), dot(d, e[2])};
    }
    Vec3 to_global(const Vec3& l) const { return origin + l.x * e[0] + l.y * e[1] + l.z * e[2]; }
    Vec3 lo() const { return die ? Vec3{-radius, -radius, 0.0} : Vec3{}; }
    Vec3 hi() const { return die ? Vec3{radius, radius, height} : length; }
    double volume() const { return die ? kPi * radius * radius * height : length.x * length.y * length.z; }
    // Whether a sphere of radius r centred at local l lies inside.
    bool holds(const Vec3& l, double r) const {
        if (!die) return true;
        const double rho = radius - r;
        return rho > 0.0 && l.x * l.x + l.y * l.y <= rho * rho && l.z >= r && l.z <= height - r;
    }
};

// The die of a case: its first cylinder, the plane whose normal points along the axis (lower)
// and the one whose normal points against it (upper). Empty optional when there is none.
std::optional<Container> find_die(const Case& c);

Container box_container(const Case& c);

// Slabs per axis for the uniformity metric (and the voxels of the balanced insertion): about 40
// particles per slab cell, between 2 and 5 slabs.
int slab_count(std::size_t n);

}  // namespace sdem::generation
