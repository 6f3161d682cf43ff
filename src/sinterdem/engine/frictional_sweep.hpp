// The force pass over a run of pairs that are all frictional (no neck, no bond, no sintering pair
// active), for processors with AVX-512 (every build has it, chosen at run time): the batched
// law's inputs are built eight pairs at a time from the particles' packed rows (KinematicRow) with
// vector loads and transposes, the geometry and the law are evaluated on those registers (the
// templates of contact/geometry.hpp and contact/frictional_law.hpp, lane type
// simd::avx512::Lanes), and the outputs go back to the pair arrays with masked vector stores. The
// law and its sources are hertz_mindlin.hpp's (paper Eq. 1-2, Mindlin and Coulomb); signs as
// there: n points from i to j, the stored force is the one on i.
//
// Every pair of the run goes through the law, touching or not (the law's lanes are independent,
// so the lanes of pairs that do not touch are computed and thrown away); only the touching ones
// are stored (the force pass's second pass adds them to the particles). Each number is computed by the same
// operations in the same order as in Simulation::compute_forces' value-by-value path (the same
// templates, lane type double there), so the results are equal to the bit, whichever path a run
// takes (test_frictional_batch: FrictionalSweep.EqualsTheScalarPathPairByPair and
// FrictionalSweep.EqualsTheReferenceOnEveryBranch;
// test_stress_and_determinism: ForcePassOnEveryIsa.EqualsTheBasePathToTheBit; tools/isa_check.sh
// compares every instruction set of the processor and a portable build with a native one).
#pragma once

#include <cstdint>

#include "sinterdem/contact/frictional_batch.hpp"
#include "sinterdem/contact/pair_parameters.hpp"
#include "sinterdem/core/vec3.hpp"

namespace sdem {

// The torques a pair contact puts on its i (on[0]) and its j (on[1]), by pair: the force pass's
// first pass writes them with the pair's force, its second adds them to the particles.
struct PairTorques {
    Vec3 on[2];
};

// What a contact reads of a particle, packed into three 32-byte rows (a cache line and a half, where
// the separate arrays take five lines): position and radius, velocity and 1/mass, angular
// velocity (the velocities those at the contact time, which only the rows hold: Simulation::kin_).
struct alignas(32) KinematicRow {
    double x[4];  // x, y, z, radius
    double v[4];  // v_x, v_y, v_z, 1/mass
    double w[4];  // w_x, w_y, w_z, 0
    Vec3 velocity() const { return {v[0], v[1], v[2]}; }
    Vec3 angular_velocity() const { return {w[0], w[1], w[2]}; }
};

inline KinematicRow kinematic_row(const Vec3& x, double radius, const Vec3& v, double inv_mass,
                                  const Vec3& w) {
    return {{x.x, x.y, x.z, radius}, {v.x, v.y, v.z, inv_mass}, {w.x, w.y, w.z, 0.0}};
}

// The row's position, radius and 1/mass set, its velocities kept.
inline void set_geometry(KinematicRow& row, const Vec3& x, double radius, double inv_mass) {
    row.x[0] = x.x, row.x[1] = x.y, row.x[2] = x.z, row.x[3] = radius, row.v[3] = inv_mass;
}

// The row's velocities set, the rest kept.
inline void set_contact_velocities(KinematicRow& row, const Vec3& v, const Vec3& w) {
    row.v[0] = v.x, row.v[1] = v.y, row.v[2] = v.z;
    row.w[0] = w.x, row.w[1] = w.y, row.w[2] = w.z, row.w[3] = 0.0;
}

inline constexpr int kPeriodicImages = 27;  // the shift table's length (PeriodicBox::shifts)

struct FrictionalSweep {
    // Particles (read): their kinematic rows, filled before the sweep, and materials.
    const KinematicRow* kin = nullptr;
    const std::int32_t* material = nullptr;
    // Pair parameters per (material i, material j), nm x nm; when `uniform`, every entry is the
    // same and the batch's parameter lanes are already filled.
    const PairParameters* params = nullptr;
    int nm = 0;
    bool uniform = false;
    // Pair list (read): owner i and partner j of pair k, the periodic image of j.
    const std::uint32_t* owner = nullptr;
    const std::uint32_t* partner = nullptr;
    const std::uint8_t* image = nullptr;
    const Vec3* shift = nullptr;
    // Pair contacts (read and written): whether they touch, history, force and torques of a touching
    // pair, and its normal elastic force only with `store_forces`.
    std::uint8_t* touching = nullptr;
    Vec3* tangential = nullptr;
    Vec3* force = nullptr;
    double* normal_elastic = nullptr;
    bool store_forces = true;
    PairTorques* torques = nullptr;
};

// Whether the vector sweep runs: on processors with AVX-512, unless the kernels' instruction set
// is set lower (simd/isa.hpp: SINTERDEM_ISA, simd::use_isa), as the tests do to compare it with
// the pair-by-pair path.
bool frictional_sweep_available();

// Pairs [k_begin, k_end), every one frictional: contact test, law and stores. Only where
// frictional_sweep_available().
void sweep_frictional_pairs(const FrictionalSweep& s, FrictionalBatch& batch, std::uint32_t k_begin,
                            std::uint32_t k_end, double dt);

namespace detail {
// The AVX-512 build (frictional_sweep_avx512.cpp).
void sweep_frictional_pairs_avx512(const FrictionalSweep& s, FrictionalBatch& batch, std::uint32_t k_begin,
                                   std::uint32_t k_end, double dt);
}  // namespace detail

}  // namespace sdem
