// Particle size distributions by volume (docs/interface.md §3, [particles.generate] size): lognormal
// truncated to [min_diameter, max_diameter], or a table of cumulative volume fraction against diameter as a
// laser-diffraction analyser reports it.
//
// A distribution by volume, Q3(d), gives the fraction of the solid volume in particles smaller
// than d. The number distribution that has it is dQ0 ∝ d^-3 dQ3: drawing diameters from Q3 itself
// would put far too much volume into the coarse particles. Both kinds are held as Q3 piecewise
// linear in ln d on a fine grid; within a grid interval the number density is then exactly
// ∝ e^{-3 ln d}, which is integrated and inverted in closed form, so a sample follows the
// tabulated Q3 exactly in expectation.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "sinterdem/io/case.hpp"

namespace sdem {

struct VolumeQuantiles {
    double d10 = 0.0, d50 = 0.0, d90 = 0.0;  // m
};

class SizeDistribution {
  public:
    explicit SizeDistribution(const SizeDistributionConfig& config);

    // Q3(d): volume fraction of the particles with a diameter below d.
    double cumulative_volume(double d) const;
    // d with Q3(d) = q, q in [0, 1] (d50 by volume for q = 0.5). Closed form for the lognormal.
    double volume_quantile(double q) const;
    VolumeQuantiles volume_quantiles() const;

    // Inverse of the number distribution Q0: the diameter below which a fraction u of the
    // particles lie, u in [0, 1].
    double number_quantile(double u) const;
    // Number-weighted moment E0[d^k] (k = 3: mean d^3, so the mean particle volume is pi/6 E0[d^3]).
    double number_moment(int k) const;
    double mean_particle_volume() const;

    double min_diameter() const { return d_.front(); }
    double max_diameter() const { return d_.back(); }

    // n diameters, stratified: one uniform draw in each of n equal slices of Q0, in random
    // order; a slice that spans volumes more than 25 % apart (only in the coarse tail) gets its
    // mean volume instead. The sample's volume distribution and total volume then follow the
    // request much more closely than independent draws: the coarse tail, which carries the
    // volume in few particles, is not left to chance. Deterministic for a seed.
    std::vector<double> sample(std::size_t n, std::uint64_t seed) const;

  private:
    void build_number_cdf();
    bool has_density(double d) const;  // whether particles of diameter d occur

    SizeDistributionConfig config_;
    // Grid in x = ln d (ascending), Q3 at the grid points (q3_[0] > 0 for a table that starts
    // above zero: that volume sits at the first diameter), and the number CDF, normalized to 1.
    std::vector<double> x_, d_, q3_, q0_;
    double q0_total_ = 0.0;       // the number CDF's total before normalization, in units of e^{-3 x_0}
    double number_weight_ = 0.0;  // integral of d^-3 dQ3 [m^-3]
};

// d10/d50/d90 by volume of a sample of diameters (any order): the diameters at which the
// cumulative volume, counting each particle at its midpoint, crosses 10/50/90 %.
VolumeQuantiles sample_volume_quantiles(std::span<const double> diameters);
// Any volume quantile q in [0, 1] of a sample.
double sample_volume_quantile(std::span<const double> diameters, double q);

// Random numbers of the generator: 64-bit SplitMix (seeding) and uniform doubles in [0, 1) from
// std::mt19937_64, whose sequence the C++ standard fixes (std::uniform_real_distribution is not
// portable across standard libraries, so it is not used).
std::uint64_t splitmix64(std::uint64_t& state);
std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream);

}  // namespace sdem
