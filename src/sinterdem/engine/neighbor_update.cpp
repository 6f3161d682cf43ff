// The neighbour rebuild: wrap, grid and sort, reorder the particle arrays, carry the contact
// history over by particle identity.
#include "sinterdem/engine/simulation.hpp"

#include <algorithm>
#include <cmath>

#include "sinterdem/core/parallel.hpp"

namespace sdem {

namespace {

// a[k * width + w] = a_before[order[k] * width + w], w < width (1 for the particle arrays, the
// number of walls for the dense particle x wall arrays), through a scratch array of the same type
// that keeps the old one for the next array: no allocation and no zero-fill from one build to the
// next (both were about half of the reordering, serial).
template <class T>
void permute(std::vector<T>& a, const std::vector<std::uint32_t>& order, std::vector<T>& scratch,
             std::size_t width = 1) {
    if (width == 0) return;
    const std::size_t n = order.size();
    scratch.resize(a.size());
    T* const b = scratch.data();
    const T* const from = a.data();
    const std::uint32_t* const o = order.data();
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
    for (std::size_t k = 0; k < n; ++k)
        for (std::size_t w = 0; w < width; ++w) b[k * width + w] = from[std::size_t(o[k]) * width + w];
    a.swap(scratch);
}

}  // namespace

void Simulation::rebuild() {
    const std::size_t n = p_.size(), nw = walls_.size();
    const bool parallel = n >= kParallelMin;
#pragma omp parallel for schedule(static) if (parallel)
    for (std::size_t i = 0; i < n; ++i) box_.wrap(p_.x[i]);

    double max_r = 0.0;
    for (double r : p_.radius) max_r = std::max(max_r, r);
    grid_ = make_grid(box_, p_.x, 2.0 * max_r + skin_);
    const std::vector<std::uint32_t> order = sort_by_cell(grid_, p_.x);

    permute(p_.id, order, reorder_.i64);
    permute(p_.material, order, reorder_.i32);
    permute(p_.x, order, reorder_.vec3);
    permute(p_.v, order, reorder_.vec3);
    permute(p_.w, order, reorder_.vec3);
    permute(kin_, order, reorder_.rows);
    permute(p_.f, order, reorder_.vec3);
    permute(p_.t, order, reorder_.vec3);
    permute(p_.radius, order, reorder_.real);
    permute(p_.radius0, order, reorder_.real);
    permute(p_.mass, order, reorder_.real);
    permute(p_.mass_scale, order, reorder_.real);
    permute(p_.inv_mass, order, reorder_.real);
    permute(p_.inv_inertia, order, reorder_.real);
    permute(wc_.tangential, order, reorder_.vec3_rows, nw);
    permute(wc_.force, order, reorder_.vec3_rows, nw);
    permute(wc_.normal_elastic, order, reorder_.real_rows, nw);
    permute(wc_.lever, order, reorder_.real_rows, nw);
    permute(wc_.normal, order, reorder_.vec3_rows, nw);
    permute(wc_.touching, order, reorder_.byte_rows, nw);

    // The old list and its contacts stay until their history is carried over; the arrays of the
    // list before are reused, so only their growth is zero-filled.
    std::swap(pairs_, pairs_before_);
    std::swap(pc_, pc_before_);
    build_pair_list(grid_, box_, p_.x, p_.radius, skin_, pairs_);
    transpose_stale_ = true;
    const std::size_t m = pairs_.size();
    pc_.size_to(m);
    pair_torques_.resize(m);
    list_contributions(pairs_, p_.id);

    // Every new pair starts fresh, unless the pair touched or had sintered in the old list: then
    // its history (the History fields of kPairFields) comes along, flipped as declared when the
    // pair's order swaps, so that "j relative to i" holds for the new lower index. The old list
    // holds a pair at its lower old index.
    const PairList& old = pairs_before_;
    const PairContacts& oc = pc_before_;
    const bool have_old = old.begin.size() == n + 1;
#pragma omp parallel for schedule(static) if (parallel)
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint32_t a = order[i];
        for (std::uint32_t k = pairs_.begin[i]; k < pairs_.begin[i + 1]; ++k) {
            const std::uint32_t b = order[pairs_.partner[k]];
            const std::uint32_t lo = std::min(a, b), hi = std::max(a, b);
            std::uint32_t q = have_old ? old.begin[lo] : 0;
            const std::uint32_t q_end = have_old ? old.begin[lo + 1] : 0;
            while (q < q_end && !(old.partner[q] == hi && (oc.touching[q] || oc.state[q] != kFrictional)))
                ++q;
            const bool carried = q < q_end, swapped = !(a < b);
            for_each_pair_field(pc_, [&](const auto& field, auto& array) {
                using T = typename std::decay_t<decltype(array)>::value_type;
                if (!carried || field.role == PairRole::Output) {
                    array[k] = T{};
                } else if (field.role == PairRole::Touching) {
                    array[k] = T{1};
                } else {
                    const T& was = (oc.*field.member)[q];
                    if constexpr (std::is_same_v<T, Vec3>) {
                        array[k] = swapped && field.swap == OnSwap::Negate ? -was : was;
                    } else {
                        array[k] = swapped && field.swap == OnSwap::Negate ? T(-was) : was;
                    }
                }
            });
        }
    }

    p_.x_at_build = p_.x;
    p_.radius_at_build = p_.radius;
    growth_since_build_ = 0.0;
    index_stale_ = true;
    kin_fresh_ = false;
    ++builds_;
}

void Simulation::update_neighbors(const Drift& drift) {
    // The usual test (a particle moved or grew by half the skin) only prompts the exact one, which
    // looks at the pairs of the fast particles (pair_list_may_miss_contact).
    if (std::sqrt(drift.max_d2) + drift.max_dr > 0.5 * skin_ &&
        pair_list_may_miss_contact(grid_, box_, p_.x_at_build, p_.radius_at_build, p_.x,
                                   std::max(drift.max_dr, 0.0), skin_, moved_))
        rebuild();
}

}  // namespace sdem
