// The vector sweep (frictional_sweep.hpp) for AVX-512, eight pairs per vector; built for AVX-512
// (cmake/SinterdemIsa.cmake) and called only on processors that have it. Nothing with external
// linkage from a header here (src/sinterdem/simd/README.md): the transposes and masked loads come
// from simd/avx512.hpp; the geometry (contact/geometry.hpp) and the law (contact/frictional_law.hpp)
// are the templates of every path, here with lane type simd::avx512::Lanes (simd/avx512_lanes.hpp),
// evaluated on registers.
#include "sinterdem/contact/frictional_law.hpp"
#include "sinterdem/contact/geometry.hpp"
#include "sinterdem/engine/frictional_sweep.hpp"
#include "sinterdem/simd/avx512.hpp"
#include "sinterdem/simd/avx512_lanes.hpp"

namespace sdem::detail {

using namespace simd::avx512;

void sweep_frictional_pairs_avx512(const FrictionalSweep& s, FrictionalBatch& b, std::uint32_t k_begin,
                                   std::uint32_t k_end, double dt) {
    constexpr int kLanes = 8;
    static_assert(FrictionalBatch::kSize % kLanes == 0);
    // The periodic shifts as rows of four, for aligned loads.
    alignas(32) double shift[kPeriodicImages][4];
    for (int m = 0; m < kPeriodicImages; ++m) _mm256_store_pd(shift[m], load3(s.shift[m]));
    for (std::uint32_t k0 = k_begin; k0 < k_end; k0 += FrictionalBatch::kSize) {
        const int nb = static_cast<int>(min_u32(FrictionalBatch::kSize, k_end - k0));
        // The next batch's partners' rows, asked for a batch ahead (up to a cell layer away, beyond
        // what the hardware prefetcher follows).
        for (std::uint32_t k = k0 + FrictionalBatch::kSize,
                           e = min_u32(k_end, k0 + 2 * FrictionalBatch::kSize);
             k < e; ++k) {
            const char* row = reinterpret_cast<const char*>(&s.kin[s.partner[k]]);  // 96 bytes: two lines
            __builtin_prefetch(row, 0, 3);
            __builtin_prefetch(row + 64, 0, 3);
        }
        for (int g = 0; g * kLanes < nb; ++g) {
            const int l0 = g * kLanes, nv = min_int(kLanes, nb - l0);
            const std::uint32_t kg = k0 + l0;
            const auto valid = static_cast<__mmask8>((1u << nv) - 1u);
            __m256d row_d[kLanes], row_v[kLanes], row_wi[kLanes], row_wj[kLanes];
            for (int p = 0; p < kLanes; ++p) {
                const std::uint32_t k = kg + (p < nv ? p : nv - 1);  // spare lanes repeat a pair
                const KinematicRow& a = s.kin[s.owner[k]];
                const KinematicRow& c = s.kin[s.partner[k]];
                const __m256d xi = _mm256_load_pd(a.x), vi = _mm256_load_pd(a.v);
                const __m256d xj = _mm256_load_pd(c.x), vj = _mm256_load_pd(c.v);
                // d = (x_j + shift) - x_i, dv = v_j - v_i, as Simulation::compute_forces has them;
                // the fourth lanes then take r_i, r_j, 1/m_i and 1/m_j.
                const __m256d d = _mm256_sub_pd(_mm256_add_pd(xj, _mm256_load_pd(shift[s.image[k]])), xi);
                row_d[p] = _mm256_blend_pd(d, xi, 0x8);
                row_v[p] = _mm256_blend_pd(_mm256_sub_pd(vj, vi), xj, 0x8);
                row_wi[p] = _mm256_blend_pd(_mm256_load_pd(a.w), vi, 0x8);
                row_wj[p] = _mm256_blend_pd(_mm256_load_pd(c.w), vj, 0x8);
            }
            __m512d dx, dy, dz, ri, dvx, dvy, dvz, rj, wix, wiy, wiz, inv_mi, wjx, wjy, wjz, inv_mj;
            transpose_8x4(row_d, dx, dy, dz, ri);
            transpose_8x4(row_v, dvx, dvy, dvz, rj);
            transpose_8x4(row_wi, wix, wiy, wiz, inv_mi);
            transpose_8x4(row_wj, wjx, wjy, wjz, inv_mj);
            if (!s.uniform)
                for (int p = 0; p < nv; ++p) {
                    const std::uint32_t k = kg + p;
                    const PairParameters& pp =
                        s.params[std::size_t(s.material[s.owner[k]]) * s.nm + s.material[s.partner[k]]];
                    b.e_star[l0 + p] = pp.e_star;
                    b.g_star[l0 + p] = pp.g_star;
                    b.friction[l0 + p] = pp.friction;
                    b.damping_ratio[l0 + p] = pp.damping_ratio;
                }
            // A contact unless |d|^2 >= (r_i + r_j)^2 (so NaN is one), as the pair-by-pair path has it.
            const Lanes dist2 = squared_length(Lanes(dx), Lanes(dy), Lanes(dz));
            const PairKinematicsOf<Lanes> kin =
                pair_kinematics(Lanes(dx), Lanes(dy), Lanes(dz), dist2, Lanes(ri), Lanes(rj), Lanes(dvx),
                                Lanes(dvy), Lanes(dvz), Lanes(wix), Lanes(wiy), Lanes(wiz), Lanes(wjx),
                                Lanes(wjy), Lanes(wjz), Lanes(inv_mi), Lanes(inv_mj));
            const __mmask8 touching = (!(dist2 >= kin.rsum * kin.rsum)).m & valid;
            // The history of a pair that touched at the last step, else +0.
            __m512d hx0, hy0, hz0;
            load_vec3s(s.tangential + kg, nv, hx0, hy0, hz0);
            const __m128i had_bytes = _mm_maskz_loadu_epi8(valid, s.touching + kg);
            const auto had = static_cast<__mmask8>(_mm_test_epi8_mask(had_bytes, had_bytes));
            Lanes hx(_mm512_maskz_mov_pd(had, hx0)), hy(_mm512_maskz_mov_pd(had, hy0)),
                hz(_mm512_maskz_mov_pd(had, hz0));
            const frictional::Contact<Lanes> c =
                frictional::evaluate(kin, load(b.e_star + l0), load(b.g_star + l0), load(b.friction + l0),
                                     load(b.damping_ratio + l0), dt, hx, hy, hz);
            const PairLoadOf<Lanes> f =
                pair_load(kin.nx, kin.ny, kin.nz, c.normal, c.t.x, c.t.y, c.t.z, kin.di, kin.dj);
            // Stores of the touching pairs: whether they touch, history, force, torques and
            // (store_forces) normal elastic force.
            _mm_mask_storeu_epi8(s.touching + kg, valid, _mm_maskz_set1_epi8(touching, 1));
            store_vec3s(s.tangential + kg, touching, hx.v, hy.v, hz.v);
            store_vec3s(s.force + kg, touching, f.fx.v, f.fy.v, f.fz.v);
            if (s.store_forces) _mm512_mask_storeu_pd(s.normal_elastic + kg, touching, c.elastic.v);
            // The torques lane by lane (a PairTorques is six doubles), through one row per component.
            alignas(64) double t[6][kLanes];
            _mm512_store_pd(t[0], f.tix.v);
            _mm512_store_pd(t[1], f.tiy.v);
            _mm512_store_pd(t[2], f.tiz.v);
            _mm512_store_pd(t[3], f.tjx.v);
            _mm512_store_pd(t[4], f.tjy.v);
            _mm512_store_pd(t[5], f.tjz.v);
            for (std::uint32_t m = touching; m != 0;) {
                const int l = __builtin_ctz(m);
                m &= m - 1;
                s.torques[kg + static_cast<std::uint32_t>(l)] = {
                    {{t[0][l], t[1][l], t[2][l]}, {t[3][l], t[4][l], t[5][l]}}};
            }
        }
    }
}

}  // namespace sdem::detail
