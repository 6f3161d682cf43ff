// The force pass over a run of pairs that are all frictional (no neck, no bond, no sintering pair
// active), for processors with AVX-512 (every build has it, chosen at run time): the batched
// law's inputs are built eight pairs at a time from the particles' packed rows (KinematicRow) with
// vector loads and transposes, instead of being copied value by value into the batch, and its
// outputs go back to the pair arrays with masked vector stores. The law and its sources are
// hertz_mindlin.hpp's (paper Eq. 1-2, Mindlin and Coulomb); signs as there: n points from i to j,
// the stored force is the one on i.
//
// Every pair of the run goes into the batch, touching or not (the law's lanes are independent, so
// the lanes of pairs that do not touch are computed and thrown away); only the touching ones are
// stored and added to their particles, in pair order. Each number is computed by the same
// operations in the same order as in Simulation::compute_forces' value-by-value path (the geometry
// there, the law in frictional_batch_kernel.inc), so the results are equal to the bit, whichever
// path a run takes (test_frictional_batch: FrictionalSweep.EqualsTheScalarPathPairByPair;
// test_stress_and_determinism: ForcePassOnEveryIsa.EqualsTheBasePathToTheBit; tools/isa_check.sh
// compares every instruction set of the processor and a portable build with a native one).
#pragma once

#include <cstdint>

#include "sinterdem/contact/frictional_batch.hpp"
#include "sinterdem/contact/pair_parameters.hpp"
#include "sinterdem/core/vec3.hpp"

namespace sdem {

// A particle's force and torque sums while the force pass adds its contacts up, in one cache
// line: F_x, F_y, F_z, 0, T_x, T_y, T_z, 0 (pass 2 moves them into Particles::f and t). One
// vector load, add and store per contact and particle, where three-vectors took eighteen.
struct alignas(64) ForceRow {
    double v[8] = {};
    Vec3 force() const { return {v[0], v[1], v[2]}; }
    Vec3 torque() const { return {v[4], v[5], v[6]}; }
    // += f, += t (a contact's force on its i); add_reaction: -= f, += t (on its j).
    void add(const Vec3& f, const Vec3& t) {
        v[0] += f.x, v[1] += f.y, v[2] += f.z, v[4] += t.x, v[5] += t.y, v[6] += t.z;
    }
    void add_reaction(const Vec3& f, const Vec3& t) {
        v[0] -= f.x, v[1] -= f.y, v[2] -= f.z, v[4] += t.x, v[5] += t.y, v[6] += t.z;
    }
};

// What a contact reads of a particle, packed into three 32-byte rows (a cache line and a half, where
// the separate arrays take five lines): position and radius, velocity and 1/mass, angular
// velocity (the velocities those at the contact time, Particles::v_contact and w_contact).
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
    // Pair contacts (read and written). The force and normal elastic force of a touching pair are
    // stored only with `store_forces` (the late pairs' forces always: pass 2 adds them).
    std::uint8_t* touching = nullptr;
    Vec3* tangential = nullptr;
    Vec3* force = nullptr;
    double* normal_elastic = nullptr;
    bool store_forces = true;
    // Particle sums (added to) and the j-torques kept for pass 2 of late pairs.
    ForceRow* sums = nullptr;
    Vec3* torque_late = nullptr;
};

// Whether the vector sweep runs: on processors with AVX-512, unless the kernels' instruction set
// is set lower (simd/isa.hpp: SINTERDEM_ISA, simd::use_isa), as the tests do to compare it with
// the pair-by-pair path.
bool frictional_sweep_available();

// Pairs [k_begin, k_end), every one frictional: contact test, law, stores, and the sums (a pair
// whose partner is >= late_from keeps j's force and torque for pass 2). Only where
// frictional_sweep_available().
void sweep_frictional_pairs(const FrictionalSweep& s, FrictionalBatch& batch, std::uint32_t k_begin,
                            std::uint32_t k_end, std::uint32_t late_from, double dt);

namespace detail {
// The AVX-512 build (frictional_sweep_avx512.cpp).
void sweep_frictional_pairs_avx512(const FrictionalSweep& s, FrictionalBatch& batch, std::uint32_t k_begin,
                                   std::uint32_t k_end, std::uint32_t late_from, double dt);
}  // namespace detail

}  // namespace sdem
