// Random sequential insertion of the grains into the container, without overlap, largest first,
// the phases balanced over a voxel grid (docs/specimen-generation.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include "sinterdem/core/vec3.hpp"
#include "sinterdem/generate/container.hpp"

namespace sdem::generation {

// A uniform double in [0, 1) from the top 53 bits of a draw.
double unit_double(std::mt19937_64& rng);

struct Grain {
    int phase = 0;
    double radius = 0.0;  // final radius
    Vec3 local{};         // centre in the container's local frame
};

// Inserts the grains (radii scaled by g) at random without overlap. The phases are balanced over
// a voxel grid: each grain goes to a voxel drawn with a weight equal to how much volume of its
// phase the voxel still lacks (its share of the container, times the phase's total), so the
// mixture is random at the particle scale but uniform at the voxel scale. Returns false if a
// grain found no place.
bool insert_grains(std::vector<Grain>& grains, const Container& k, double g, int voxels, std::size_t phases,
                   std::uint64_t seed);

}  // namespace sdem::generation
