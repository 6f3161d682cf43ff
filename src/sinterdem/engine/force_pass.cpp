// The force pass: Simulation::compute_forces (docs/design.md, "One step", item 4).
#include "sinterdem/engine/simulation.hpp"

#include <algorithm>
#include <atomic>
#include <bit>
#include <thread>

#include <omp.h>

#include <cmath>
#include <limits>
#include <numeric>
#include "sinterdem/core/parallel.hpp"

#include <fmt/format.h>

#include "sinterdem/contact/bond.hpp"
#include "sinterdem/contact/bond_batch.hpp"
#include "sinterdem/contact/frictional_batch.hpp"
#include "sinterdem/contact/geometry.hpp"
#include "sinterdem/contact/hertz_mindlin.hpp"
#include "sinterdem/contact/neck.hpp"
#include "sinterdem/contact/neck_batch.hpp"
#include "sinterdem/contact/regimes.hpp"
#include "sinterdem/contact/restitution.hpp"
#include "sinterdem/contact/sintering.hpp"
#include "sinterdem/core/constants.hpp"
#include "sinterdem/core/deterministic_sum.hpp"
#include "sinterdem/core/error.hpp"
#include "sinterdem/engine/frictional_sweep.hpp"
#include "sinterdem/engine/local_damping.hpp"

namespace sdem {

namespace {

// The pair's kinematics into lane L of a batch: the frictional, bond and neck batches hold the
// same fields for them.
template <class Batch>
inline void put_pair_kinematics(Batch& b, int l, const Vec3& d, double dist2, double ri, double rj,
                                const Vec3& dv, const Vec3& wi, const Vec3& wj, double inv_mi,
                                double inv_mj) {
    b.dx[l] = d.x;
    b.dy[l] = d.y;
    b.dz[l] = d.z;
    b.dist2[l] = dist2;
    b.ri[l] = ri;
    b.rj[l] = rj;
    b.dvx[l] = dv.x;
    b.dvy[l] = dv.y;
    b.dvz[l] = dv.z;
    b.wix[l] = wi.x;
    b.wiy[l] = wi.y;
    b.wiz[l] = wi.z;
    b.wjx[l] = wj.x;
    b.wjy[l] = wj.y;
    b.wjz[l] = wj.z;
    b.inv_mi[l] = inv_mi;
    b.inv_mj[l] = inv_mj;
}

// Whether every pair is frictional (kFrictional is 0): an OR of the state bytes, which the compiler
// vectorises (std::any_of, with its early exit, goes byte by byte).
bool all_frictional(std::span<const std::uint8_t> state) {
    static_assert(kFrictional == 0);
    std::uint8_t any = 0;
    for (const std::uint8_t st : state) any |= st;
    return any == 0;
}

}  // namespace

double Simulation::compute_forces(bool kick, double half_dt, bool keep_pair_forces) {
    const std::size_t n = p_.size(), nw = walls_.size();
    const double dt = last_dt_;
    const Vec3* x = p_.x.data();
    const Vec3* v = p_.v_contact.data();
    const Vec3* w = p_.w_contact.data();
    const double* rad = p_.radius.data();
    const double* inv_m = p_.inv_mass.data();
    const std::int32_t* mat = p_.material.data();
    const std::uint32_t* begin = pairs_.begin.data();
    const std::uint32_t* partner = pairs_.partner.data();
    const std::uint32_t* owner = pairs_.owner.data();
    const std::uint8_t* image = pairs_.image.data();
    const Vec3* shift = shifts_.data();
    const PairParameters* params = pair_params_.data();
    const int nm = nm_;
    // The constants of the neck laws per pair of materials follow s D_eff and s, which change with
    // the temperature (update_temperature) and are also restored from a checkpoint.
    for (std::size_t k = 0; k < sintering_.size(); ++k)
        if (sintering_[k] &&
            (neck_constants_[k].d_eff != d_eff_[k] || neck_constants_[k].activation != activation_[k]))
            neck_constants_[k] = make_neck_constants(*sintering_[k], d_eff_[k], activation_[k]);
    const NeckConstants* neck_constants = neck_constants_.data();

    // Pass 1: pair contacts, layer by layer (the z-layers of the cell grid, PairList::layer_begin).
    // A pair listed at i in layer s has j in layer s or s + 1 (the late pairs across a periodic z
    // boundary excepted), so one thread sweeps a whole layer in pair order and adds each contact's
    // force to i and to j at once. Even layers go first; an odd layer starts once both even layers
    // around it are done. No two threads then write the same particle, and every particle's sum
    // has one order (its even layer's sweep, then the odd one's, then its late pairs in pass 2),
    // whatever the number of threads. Frictional contacts are gathered into batches for the
    // vectorised law; necks and bonds are evaluated one by one in the same sweep.
    const std::uint32_t* layer = pairs_.layer_begin.data();
    const std::size_t layers = pairs_.layer_begin.empty() ? 0 : pairs_.layer_begin.size() - 1;
    ForceRow* sums = force_rows_.data();
    Vec3* torque_late = torque_late_.data();
    std::vector<std::atomic<std::uint32_t>> layer_done(layers);
    // Which layers a thread has taken, for pass 1 and for pass 2 (see the sweep order below).
    std::vector<std::atomic<std::uint8_t>> layer_taken(layers), layer_taken_pass2(layers);
    const auto take = [](std::atomic<std::uint8_t>& flag) {
        return flag.load(std::memory_order_relaxed) == 0 && flag.exchange(1, std::memory_order_acq_rel) == 0;
    };
    // The pair arrays the pass touches every step, as plain pointers: a byte store through
    // pc_.touching could otherwise alias every vector's own pointers and force their reload.
    std::uint8_t* const pc_touching = pc_.touching.data();
    std::uint8_t* const pc_state = pc_.state.data();
    Vec3* const pc_tangential = pc_.tangential.data();
    Vec3* const pc_force = pc_.force.data();
    double* const pc_elastic = pc_.normal_elastic.data();
    const std::uint8_t* const active = sintering_active_.data();
    const bool uniform_params = uniform_pair_params_;
    // Layers whose pairs are all frictional can take the vector sweep (frictional_sweep.hpp), when
    // no pair of materials sinters at this temperature.
    const bool vector_sweep =
        frictional_sweep_available() && std::none_of(sintering_active_.begin(), sintering_active_.end(),
                                                     [](std::uint8_t a) { return a != 0; });
    KinematicRow* const kin = kin_.data();
    // The rows are fresh when advance() has just written them and nothing has moved the particles
    // or changed their radii since; they serve one pass.
    const bool refresh_kin = vector_sweep && !kin_fresh_;
    kin_fresh_ = false;
    // The velocities at the contact time are in the rows alone after a drift for the sweep; the
    // arrays are needed to fill the rows again, by the walls and by the pair-by-pair path.
    if (contact_velocities_in_rows_ && (refresh_kin || nw > 0 || !vector_sweep || !all_frictional(pc_.state)))
        sync_contact_velocities();
    FrictionalSweep frictional{
        kin,         mat,           params,   nm,         uniform_params,   owner, partner,    image, shift,
        pc_touching, pc_tangential, pc_force, pc_elastic, keep_pair_forces, sums,  torque_late};
    double z = 0.0;
    // Each thread has its own copies of the pointers (firstprivate): shared ones would be read
    // through the outlined region's argument block after every store.
#pragma omp parallel if (n >= kParallelMin)                                                                 \
    firstprivate(x, v, w, rad, inv_m, mat, begin, partner, owner, image, shift, params, nm, neck_constants, \
                 layer, layers, sums, torque_late, pc_touching, pc_state, pc_tangential, pc_force,          \
                 pc_elastic, active, uniform_params, dt, vector_sweep, frictional, kin, refresh_kin)
    {
        // Adds a contact's force F on i (and -F on j) and its torques; a late pair keeps j's torque
        // for pass 2 (its force is the pair's).
        auto apply = [&](std::uint32_t k, std::uint32_t i, std::uint32_t j, bool late, const Vec3& fk,
                         const Vec3& ti, const Vec3& tj) {
            sums[i].add(fk, ti);
            if (late) {
                torque_late[k] = tj;
                return;
            }
            sums[j].add_reaction(fk, tj);
        };
        FrictionalBatch batch;
        std::uint32_t batch_pair[FrictionalBatch::kSize], batch_owner[FrictionalBatch::kSize];
        std::uint32_t late_from = 0;  // partners from here on are late in the current layer
        // When every pair of materials has the same parameters (one material, say) the batch's
        // parameter lanes are filled once here and never copied per contact.
        if (uniform_params) {
            std::fill_n(batch.e_star, FrictionalBatch::kSize, params[0].e_star);
            std::fill_n(batch.g_star, FrictionalBatch::kSize, params[0].g_star);
            std::fill_n(batch.friction, FrictionalBatch::kSize, params[0].friction);
            std::fill_n(batch.damping_ratio, FrictionalBatch::kSize, params[0].damping_ratio);
        }
        int count = 0;  // the batch's fill, kept in a register while it is gathered
        // Bonds are gathered into their own batch. The contacts are added to the particles in the
        // order of the pair-by-pair evaluation all the same: once a bond waits, the necks after it
        // wait too (their forces kept), and every wait ends, in pair order, before the frictional
        // batch is added and at the end of the layer.
        BondBatch bonds;
        NeckBatch necks;
        enum class Waits : std::uint8_t { Done, Bond, Neck };
        struct Waiting {
            std::uint32_t k, i;
            Waits kind;  // Done: evaluated, its force and torques here; else its lane in a batch
            int lane;
            Vec3 fk, ti, tj;
        };
        constexpr int kMaxWaiting = 2 * BondBatch::kSize;
        static_assert(NeckBatch::kSize == BondBatch::kSize);
        Waiting waiting[kMaxWaiting];
        int waiting_count = 0, bond_count = 0, neck_count = 0;
        auto apply_waiting = [&] {
            bonds.count = bond_count;
            if (bond_count > 0) evaluate_bond_batch(bonds, dt);
            necks.count = neck_count;
            if (neck_count > 0) evaluate_neck_batch(necks, dt);
            for (int e = 0; e < waiting_count; ++e) {
                const Waiting& c = waiting[e];
                const std::uint32_t k = c.k, j = partner[k];
                if (c.kind == Waits::Done) {
                    apply(k, c.i, j, j >= late_from, c.fk, c.ti, c.tj);
                    continue;
                }
                const int l = c.lane;
                if (c.kind == Waits::Neck) {
                    const Vec3 fk{necks.fx[l], necks.fy[l], necks.fz[l]};
                    pc_.viscous_overlap[k] = necks.viscous_overlap[l];
                    pc_.neck_radius[k] = necks.neck_radius[l];
                    pc_.equilibrium[k] = necks.equilibrium[l] != 0.0;
                    pc_force[k] = fk;
                    pc_tangential[k] = {necks.hx[l], necks.hy[l], necks.hz[l]};
                    pc_elastic[k] = necks.fe[l];
                    pc_.normal_sintering[k] = necks.fs[l];
                    pc_state[k] = kNeck;
                    pc_touching[k] = 1;
                    apply(k, c.i, j, j >= late_from, fk, {necks.tix[l], necks.tiy[l], necks.tiz[l]},
                          {necks.tjx[l], necks.tjy[l], necks.tjz[l]});
                    continue;
                }
                const Vec3 fk{bonds.fx[l], bonds.fy[l], bonds.fz[l]};
                pc_force[k] = fk;
                pc_tangential[k] = {bonds.hx[l], bonds.hy[l], bonds.hz[l]};
                pc_elastic[k] = bonds.fe[l];
                pc_.normal_sintering[k] = 0.0;
                pc_state[k] = kBond;
                pc_touching[k] = 1;
                apply(k, c.i, j, j >= late_from, fk, {bonds.tix[l], bonds.tiy[l], bonds.tiz[l]},
                      {bonds.tjx[l], bonds.tjy[l], bonds.tjz[l]});
            }
            waiting_count = bond_count = neck_count = 0;
        };
        auto flush = [&] {
            if (waiting_count > 0) apply_waiting();
            batch.count = count;
            evaluate_frictional_batch(batch, dt);
            for (int l = 0; l < count; ++l) {
                const std::uint32_t k = batch_pair[l], j = partner[k];
                const Vec3 fk{batch.fx[l], batch.fy[l], batch.fz[l]};
                pc_force[k] = fk;
                pc_tangential[k] = {batch.hx[l], batch.hy[l], batch.hz[l]};
                pc_elastic[k] = batch.fe[l];  // (normal_sintering: 0 in this regime, never set)
                apply(k, batch_owner[l], j, j >= late_from, fk, {batch.tix[l], batch.tiy[l], batch.tiz[l]},
                      {batch.tjx[l], batch.tjy[l], batch.tjz[l]});
            }
            count = 0;
        };
        // Each thread sweeps a contiguous block of layers holding about its share of the pairs
        // (pass 2 then takes the same block's particles, which it finds in its cache): its even
        // layers, then its odd ones, those next to another thread's block last, as they may wait
        // for it.
        const auto threads = static_cast<std::size_t>(omp_get_num_threads());
        const auto me = static_cast<std::size_t>(omp_get_thread_num());
        if (refresh_kin) {  // every thread's sweep may read any particle's row
#pragma omp for schedule(static)
            for (std::size_t i = 0; i < n; ++i) kin[i] = kinematic_row(x[i], rad[i], v[i], inv_m[i], w[i]);
        }
        // The blocks hold equal numbers of pairs, not of particles: the first layer also owns the
        // pairs across the periodic z boundary, the last none beyond itself, which left the
        // first block about a tenth more work.
        const std::uint64_t pair_total = begin[n];
        const auto block_edge = [&](std::size_t part) {  // the first layer of the part-th block
            if (part >= threads) return layers;
            const auto target = static_cast<std::uint32_t>(pair_total * part / threads);
            std::size_t q = 0;
            while (q < layers && begin[layer[q]] < target) ++q;
            return q;
        };
        // After its own layers of a parity, a thread takes those of that parity left in the other
        // blocks, each block from its far end (its own thread works from the near end): a thread
        // that runs slower (its processor shared with other work) leaves layers to the others.
        // Which thread sweeps a layer changes no sum: every layer is swept in pair order, and an
        // odd layer only after the even layers on either side.
        std::vector<std::size_t> sweep;
        for (const std::size_t parity : {0, 1})
            for (std::size_t d = 0; d < threads; ++d) {
                const std::size_t part = (me + d) % threads;
                const std::size_t c0 = block_edge(part), c1 = std::max(c0, block_edge(part + 1));
                if (part != me) {
                    for (std::size_t q = c1; q-- > c0;)
                        if (q % 2 == parity) sweep.push_back(q);
                } else if (parity == 0) {
                    for (std::size_t q = c0; q < c1; ++q)
                        if (q % 2 == 0) sweep.push_back(q);
                } else {
                    for (const bool edge : {false, true})
                        for (std::size_t q = c0; q < c1; ++q)
                            if (q % 2 == 1 && (q == c0 || q + 1 == c1) == edge) sweep.push_back(q);
                }
            }
        const auto wait_for = [&](std::size_t e) {  // until layer e is swept
            for (int spins = 0; layer_done[e].load(std::memory_order_acquire) == 0; ++spins)
                spins < 4096 ? spin_pause() : std::this_thread::yield();
        };
        for (const std::size_t s : sweep) {
            if (!take(layer_taken[s])) continue;
            // Wait for the even layers that write into this one and that this one writes into (the
            // sums start at zero: pass 2 leaves them so).
            if (s % 2 == 1)
                for (const std::size_t e : {s - 1, s + 1})
                    if (e < layers) wait_for(e);
            late_from = layer[std::min(s + 2, layers)];
            const std::uint32_t k_begin = begin[layer[s]], k_end = begin[layer[s + 1]];
            if (vector_sweep) {
                if (all_frictional({pc_state + k_begin, pc_state + k_end})) {
                    sweep_frictional_pairs(frictional, batch, k_begin, k_end, late_from, dt);
                    layer_done[s].store(1, std::memory_order_release);
                    continue;
                }
            }
            // One loop over the layer's pairs, the owner's data read for each (from L1): a loop per
            // particle over its three or four pairs ends unpredictably, which cost more.
            for (std::uint32_t k = k_begin; k < k_end; ++k) {
                const std::uint32_t i = owner[k];
                const Vec3 xi = x[i], vi = v[i], wi = w[i];
                const double ri = rad[i], inv_mi = inv_m[i];
                const PairParameters* row = params + std::size_t(mat[i]) * nm;
                const std::uint32_t j = partner[k];
                const Vec3 d = x[j] + shift[image[k]] - xi;
                const double rj = rad[j], rsum = ri + rj;
                const double dist2 = norm2(d);
                const std::uint8_t previous = pc_state[k];
                const std::size_t pair = std::size_t(mat[i]) * nm + mat[j];
                const PairParameters& pp = row[mat[j]];
                if (next_state(previous, active[pair]) == kFrictional) {
                    // Written into the next slot of the batch whether it touches or not, and kept
                    // only if it does: no unpredictable branch on contact. The history of a pair
                    // that did not touch at the last step is zero, whatever its slot holds.
                    // (A NaN distance counts as a contact, so that its force names the fault.)
                    const bool touch = !(dist2 >= rsum * rsum), had = pc_touching[k] != 0;
                    pc_touching[k] = touch;
                    const int l = count;
                    batch_pair[l] = k;
                    batch_owner[l] = i;
                    put_pair_kinematics(batch, l, d, dist2, ri, rj, v[j] - vi, wi, w[j], inv_mi, inv_m[j]);
                    if (!uniform_params) {
                        batch.e_star[l] = pp.e_star;
                        batch.g_star[l] = pp.g_star;
                        batch.friction[l] = pp.friction;
                        batch.damping_ratio[l] = pp.damping_ratio;
                    }
                    // The history, or +0 without a branch (whether the pair touched is as good
                    // as random from one pair to the next): the bits masked, so the value is
                    // kept exactly.
                    const std::uint64_t keep = had ? ~std::uint64_t{0} : 0;
                    const Vec3& h = pc_tangential[k];
                    batch.hx[l] = std::bit_cast<double>(std::bit_cast<std::uint64_t>(h.x) & keep);
                    batch.hy[l] = std::bit_cast<double>(std::bit_cast<std::uint64_t>(h.y) & keep);
                    batch.hz[l] = std::bit_cast<double>(std::bit_cast<std::uint64_t>(h.z) & keep);
                    count = l + touch;
                    if (count == FrictionalBatch::kSize) flush();
                    continue;
                }
                // A neck or a bond holds beyond contact; a frictional contact ends there.
                if (dist2 >= rsum * rsum && !holds_beyond_contact(previous)) {
                    pc_touching[k] = 0;
                    continue;
                }
                const std::uint8_t state = next_state(previous, active[pair]);
                const Vec3 dv = v[j] - vi, wj = w[j];
                if (state == kBond) {
                    const int l = bond_count;
                    put_pair_kinematics(bonds, l, d, dist2, ri, rj, dv, wi, wj, inv_mi, inv_m[j]);
                    bonds.e_star[l] = pp.e_star;
                    bonds.g_star[l] = pp.g_star;
                    bonds.damping_ratio[l] = pp.damping_ratio;
                    bonds.disc[l] = sintering_[pair]->neck_elasticity == NeckElasticity::Disc ? 1.0 : 0.0;
                    bonds.viscous_overlap[l] = pc_.viscous_overlap[k];
                    bonds.neck_radius[l] = pc_.neck_radius[k];
                    const Vec3& h = pc_tangential[k];
                    bonds.hx[l] = h.x;
                    bonds.hy[l] = h.y;
                    bonds.hz[l] = h.z;
                    waiting[waiting_count++] = {k, i, Waits::Bond, l, {}, {}, {}};
                    bond_count = l + 1;
                    if (bond_count == BondBatch::kSize || waiting_count == kMaxWaiting) apply_waiting();
                    continue;
                }
                if (state == kNeck && sintering_[pair]->neck_elasticity == NeckElasticity::Disc) {
                    const SinteringConfig& sc = *sintering_[pair];
                    const NeckConstants& nc = neck_constants[pair];
                    const int l = neck_count;
                    put_pair_kinematics(necks, l, d, dist2, ri, rj, dv, wi, wj, inv_mi, inv_m[j]);
                    necks.e_star[l] = pp.e_star;
                    necks.g_star[l] = pp.g_star;
                    necks.damping_ratio[l] = pp.damping_ratio;
                    necks.sin_half[l] = nc.sin_half;
                    necks.one_minus_cos_half[l] = nc.one_minus_cos_half;
                    necks.pi_gamma[l] = nc.pi_gamma;
                    necks.viscosity_factor[l] = nc.viscosity_factor;
                    using Radius = SinteringConfig::DrivingForceRadius;
                    necks.r_bar_min[l] = sc.driving_force_radius == Radius::Min ? 1.0 : 0.0;
                    necks.r_bar_factor[l] = sc.driving_force_radius == Radius::Effective ? 1.0 : 2.0;
                    necks.tangential_viscosity_ratio[l] = sc.tangential_viscosity_ratio;
                    necks.from_frictional[l] = previous == kFrictional ? 1.0 : 0.0;
                    necks.touched[l] = pc_touching[k] != 0 ? 1.0 : 0.0;
                    necks.viscous_overlap[l] = pc_.viscous_overlap[k];
                    necks.neck_radius[l] = pc_.neck_radius[k];
                    necks.equilibrium[l] = pc_.equilibrium[k] != 0 ? 1.0 : 0.0;
                    const Vec3& h = pc_tangential[k];
                    necks.hx[l] = h.x;
                    necks.hy[l] = h.y;
                    necks.hz[l] = h.z;
                    waiting[waiting_count++] = {k, i, Waits::Neck, l, {}, {}, {}};
                    neck_count = l + 1;
                    if (neck_count == NeckBatch::kSize || waiting_count == kMaxWaiting) apply_waiting();
                    continue;
                }
                const PairKinematics g = pair_kinematics(d.x, d.y, d.z, dist2, ri, rj, dv.x, dv.y, dv.z, wi.x,
                                                         wi.y, wi.z, wj.x, wj.y, wj.z, inv_mi, inv_m[j]);
                const Vec3 nrm{g.nx, g.ny, g.nz};
                Vec3& hist = pc_tangential[k];
                rotate_history_into_plane(hist, nrm);
                carry_shear_history(previous, state, pc_touching[k] != 0, pp.g_star, g.r_star, g.overlap,
                                    hist);
                const ContactForce cf =
                    state == kNeck ? NeckLaw::evaluate({pp, *sintering_[pair], neck_constants[pair]}, g, dt,
                                                       {hist, pc_.viscous_overlap[k], pc_.neck_radius[k],
                                                        pc_.equilibrium[k]})
                                   : BondLaw::evaluate({pp, sintering_[pair]->neck_elasticity}, g, dt,
                                                       {hist, pc_.viscous_overlap[k], pc_.neck_radius[k]});
                const Vec3& ft = cf.tangential;
                const double fn_total = cf.normal_total, fn_elastic = cf.normal_elastic,
                             fn_sintering = cf.normal_sintering;
                const double di = g.di, dj = g.dj;
                const Vec3 nxf = cross(nrm, ft);
                const Vec3 fk = ft - fn_total * nrm;
                pc_force[k] = fk;
                pc_elastic[k] = fn_elastic;
                pc_.normal_sintering[k] = fn_sintering;
                pc_state[k] = state;
                pc_touching[k] = 1;
                if (waiting_count > 0) {
                    waiting[waiting_count++] = {k, i, Waits::Done, 0, fk, di * nxf, dj * nxf};
                    if (waiting_count == kMaxWaiting) apply_waiting();
                    continue;
                }
                apply(k, i, j, j >= late_from, fk, di * nxf, dj * nxf);
            }
            if (waiting_count > 0) apply_waiting();
            if (count > 0) flush();
            layer_done[s].store(1, std::memory_order_release);
        }
        // Pass 2: each particle adds its late pairs, then its walls, then gravity; with `kick`, the
        // second half kick. The particles of a layer are complete once the layer and the one
        // before it are swept (and, for the last layer, the first, which holds the late pairs), so
        // a thread goes on to them without waiting for the whole of pass 1.
        const std::uint32_t* lb = pairs_.late_begin.data();
        const std::uint32_t* lp = pairs_.late.data();
        const Vec3 g = gravity_;
        const bool gravity = g.x != 0.0 || g.y != 0.0 || g.z != 0.0;
        const double alpha = case_.simulation.local_damping;
        // Each thread takes the particles of its own block of layers, which it has just swept (in
        // its cache), then layers left in the other blocks, from their far ends.
        std::vector<std::size_t> chunks;  // layers; with no layers, chunk 0 is every particle
        if (layers == 0 && me == 0) chunks.push_back(0);
        for (std::size_t d = 0; d < threads && layers > 0; ++d) {
            const std::size_t part = (me + d) % threads;
            const std::size_t c0 = block_edge(part), c1 = std::max(c0, block_edge(part + 1));
            if (part == me) {
                for (std::size_t q = c0; q < c1; ++q) chunks.push_back(q);
            } else {
                for (std::size_t q = c1; q-- > c0;) chunks.push_back(q);
            }
        }
        double zt = 0.0;
        for (const std::size_t q : chunks) {
            if (layers > 0 && !take(layer_taken_pass2[q])) continue;
            if (layers > 0) {
                wait_for(q);
                if (q > 0) wait_for(q - 1);
                if (q + 1 == layers) wait_for(0);
            }
            const std::size_t p0 = layers > 0 ? layer[q] : 0, p1 = layers > 0 ? layer[q + 1] : n;
            for (std::size_t i = p0; i < p1; ++i) {
                Vec3 fi = sums[i].force(), ti = sums[i].torque();
                sums[i] = ForceRow{};  // for the next pass, while the row is in the cache
                for (std::uint32_t s = lb[i]; s < lb[i + 1]; ++s) {
                    const std::uint32_t k = lp[s];
                    // A pair that let go keeps its last force in its slot until the next build.
                    if (!pc_touching[k]) continue;
                    fi -= pc_force[k];
                    ti += torque_late[k];
                }
                for (std::size_t wl = 0; wl < nw; ++wl) {
                    const std::size_t c = i * nw + wl;
                    const Wall& wall = walls_[wl];
                    const WallContactGeometry geo = wall_contact(wall, x[i], rad[i]);
                    if (geo.overlap <= 0.0) {
                        wc_.touching[c] = 0;
                        wc_.tangential[c] = Vec3{};
                        wc_.force[c] = Vec3{};
                        wc_.normal_elastic[c] = 0.0;
                        continue;
                    }
                    const double lever = std::max(geo.lever, 0.0);
                    const Vec3 vrel = geo.surface_velocity - v[i] - cross(lever * w[i], geo.n);
                    const double vn = dot(vrel, geo.n);
                    const Vec3 vt = vrel - vn * geo.n;
                    const double m_star = 1.0 / inv_m[i];
                    const PairParameters& pp = wall_params_[std::size_t(mat[i]) * nw + wl];
                    const NormalForce fn = kelvin_voigt_normal(pp, rad[i], m_star, geo.overlap, -vn);
                    Vec3& hist = wc_.tangential[c];
                    rotate_history_into_plane(hist, geo.n);
                    const Vec3 ft =
                        mindlin_coulomb_tangential(pp, rad[i], m_star, geo.overlap, fn.total, vt, dt, hist);
                    const Vec3 fw = ft - fn.total * geo.n;
                    fi += fw;
                    ti += lever * cross(geo.n, ft);
                    wc_.force[c] = fw;
                    wc_.normal_elastic[c] = fn.elastic;
                    wc_.lever[c] = lever;
                    wc_.normal[c] = geo.n;
                    wc_.touching[c] = 1;
                }
                if (gravity) fi += p_.mass[i] * g;
                p_.f[i] = fi;
                p_.t[i] = ti;
                if (!kick) continue;
                const Vec3 vi = p_.v[i] + (half_dt * p_.inv_mass[i]) * damped(fi, p_.v[i], alpha);
                const Vec3 wi = p_.w[i] + (half_dt * p_.inv_inertia[i]) * damped(ti, p_.w[i], alpha);
                p_.v[i] = vi;
                p_.w[i] = wi;
                zt += (((vi.x + vi.y) + (vi.z + wi.x)) + (wi.y + wi.z)) * 0.0;
            }
        }
        // Exactly 0 unless a velocity is not finite, whatever the order of the threads' sums.
#pragma omp atomic
        z += zt;
    }

    // Wall reactions (deterministic sums over particles).
    for (std::size_t wl = 0; wl < nw; ++wl) {
        struct Acc {
            Vec3 force{};
            double normal = 0.0, stiffness = 0.0, damping = 0.0, mass = 0.0;
            int contacts = 0;
            Acc& operator+=(const Acc& o) {
                force += o.force;
                normal += o.normal;
                stiffness += o.stiffness;
                damping += o.damping;
                mass += o.mass;
                contacts += o.contacts;
                return *this;
            }
        };
        Wall& wall = walls_[wl];
        const std::size_t nwl = nw;
        const Acc a = deterministic_sum<Acc>(n, [&](std::size_t i) {
            const std::size_t c = i * nwl + wl;
            Acc r;
            if (!wc_.touching[c]) return r;
            r.force = -wc_.force[c];
            r.normal = -dot(wc_.force[c], wc_.normal[c]);
            const double u = rad[i] - wc_.lever[c];
            const PairParameters& pp = wall_params_[std::size_t(mat[i]) * nwl + wl];
            r.stiffness = hertz_stiffness(pp.e_star, rad[i], std::max(u, 0.0));
            r.mass = 1.0 / inv_m[i];
            r.damping = 2.0 * pp.damping_ratio * std::sqrt(r.mass * r.stiffness);
            r.contacts = 1;
            return r;
        });
        wall.force = a.force;
        wall.normal_force = a.normal;
        wall.stiffness = a.stiffness;
        wall.damping = a.damping;
        wall.contact_mass = a.mass;
        wall.contacts = a.contacts;
    }
    return z;
}

}  // namespace sdem
