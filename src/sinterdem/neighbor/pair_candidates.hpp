// The pair list's candidate test for one particle (build_pair_list, cell_grid.cpp), in one build
// per instruction set chosen at run time (simd/dispatch.hpp): |x_j + shift - x_i| < r_i + r_j +
// skin, the same operations in the same order in each, so each keeps the same pairs in the same
// order.
#pragma once

#include <cstddef>
#include <cstdint>

#include "sinterdem/core/vec3.hpp"

namespace sdem::detail {

// A run of candidates j in [begin, end), all seen in the periodic image `image` (shift).
struct CandidateRun {
    std::uint32_t begin, end;
    Vec3 shift;
    std::uint8_t image;
};

// The particles, as the builds read them: positions and radii, and (the vector build) the
// positions and radii as one array each.
struct CandidateScan {
    const Vec3* x = nullptr;
    const double* radius = nullptr;
    const double *column_x = nullptr, *column_y = nullptr, *column_z = nullptr, *column_r = nullptr;
    double skin = 0.0;
};

// Writes every candidate j > i of the m runs to kept_j[used...] and its image to
// kept_image[used...], advancing `used` past those within the cut-off, in order; returns the new
// `used`. Either array may be written up to eight entries past the kept ones.
using ListCandidatesFn = std::size_t(const CandidateScan& scan, std::uint32_t i, const CandidateRun* runs,
                                     int m, std::uint32_t* kept_j, std::uint8_t* kept_image,
                                     std::size_t used);

ListCandidatesFn list_candidates_base;    // cell_grid.cpp
ListCandidatesFn list_candidates_avx512;  // pair_list_avx512.cpp, eight candidates per vector

}  // namespace sdem::detail
