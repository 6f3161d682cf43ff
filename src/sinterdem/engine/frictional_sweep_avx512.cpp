// The vector sweep (frictional_sweep.hpp) for AVX-512, eight pairs per vector; built for AVX-512
// (cmake/SinterdemIsa.cmake) and called only on processors that have it. Nothing with external
// linkage from a header here (src/sinterdem/simd/README.md): the transposes and masked loads come
// from simd/avx512.hpp, the law from its AVX-512 build.
#include "sinterdem/engine/frictional_sweep.hpp"
#include "sinterdem/simd/avx512.hpp"

namespace sdem::detail {

using namespace simd::avx512;

void sweep_frictional_pairs_avx512(const FrictionalSweep& s, FrictionalBatch& b, std::uint32_t k_begin,
                                   std::uint32_t k_end, double dt) {
    constexpr int kLanes = 8, kGroups = FrictionalBatch::kSize / kLanes;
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
        std::uint32_t touch = 0;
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
            // |d|^2 = (dx dx + dy dy) + dz dz; a contact unless |d|^2 >= (r_i + r_j)^2 (so NaN is one).
            const __m512d dist2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                                                _mm512_mul_pd(dz, dz));
            const __m512d rsum = _mm512_add_pd(ri, rj);
            const __mmask8 touching =
                _mm512_cmp_pd_mask(dist2, _mm512_mul_pd(rsum, rsum), _CMP_NGE_UQ) & valid;
            touch |= std::uint32_t{touching} << l0;
            _mm512_store_pd(b.dx + l0, dx);
            _mm512_store_pd(b.dy + l0, dy);
            _mm512_store_pd(b.dz + l0, dz);
            _mm512_store_pd(b.dist2 + l0, dist2);
            _mm512_store_pd(b.ri + l0, ri);
            _mm512_store_pd(b.rj + l0, rj);
            _mm512_store_pd(b.dvx + l0, dvx);
            _mm512_store_pd(b.dvy + l0, dvy);
            _mm512_store_pd(b.dvz + l0, dvz);
            _mm512_store_pd(b.wix + l0, wix);
            _mm512_store_pd(b.wiy + l0, wiy);
            _mm512_store_pd(b.wiz + l0, wiz);
            _mm512_store_pd(b.wjx + l0, wjx);
            _mm512_store_pd(b.wjy + l0, wjy);
            _mm512_store_pd(b.wjz + l0, wjz);
            _mm512_store_pd(b.inv_mi + l0, inv_mi);
            _mm512_store_pd(b.inv_mj + l0, inv_mj);
            // The history of a pair that touched at the last step, else +0.
            __m512d hx, hy, hz;
            load_vec3s(s.tangential + kg, nv, hx, hy, hz);
            const __m128i had_bytes = _mm_maskz_loadu_epi8(valid, s.touching + kg);
            const auto had = static_cast<__mmask8>(_mm_test_epi8_mask(had_bytes, had_bytes));
            _mm512_store_pd(b.hx + l0, _mm512_maskz_mov_pd(had, hx));
            _mm512_store_pd(b.hy + l0, _mm512_maskz_mov_pd(had, hy));
            _mm512_store_pd(b.hz + l0, _mm512_maskz_mov_pd(had, hz));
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
        }
        b.count = nb;
        frictional_batch_avx512(b, dt);
        // Stores of the touching pairs: whether they touch, history, force, torques and (store_forces)
        // normal elastic force.
        for (int g = 0; g < kGroups && g * kLanes < nb; ++g) {
            const int l0 = g * kLanes, nv = min_int(kLanes, nb - l0);
            const std::uint32_t kg = k0 + l0;
            const auto valid = static_cast<__mmask8>((1u << nv) - 1u);
            const auto touching = static_cast<__mmask8>(touch >> l0);
            _mm_mask_storeu_epi8(s.touching + kg, valid, _mm_maskz_set1_epi8(touching, 1));
            store_vec3s(s.tangential + kg, touching, _mm512_load_pd(b.hx + l0), _mm512_load_pd(b.hy + l0),
                        _mm512_load_pd(b.hz + l0));
            store_vec3s(s.force + kg, touching, _mm512_load_pd(b.fx + l0), _mm512_load_pd(b.fy + l0),
                        _mm512_load_pd(b.fz + l0));
            if (s.store_forces)
                _mm512_mask_storeu_pd(s.normal_elastic + kg, touching, _mm512_load_pd(b.fe + l0));
        }
        for (std::uint32_t m = touch; m != 0;) {
            const int l = __builtin_ctz(m);
            m &= m - 1;
            s.torques[k0 + static_cast<std::uint32_t>(l)] = {
                {{b.tix[l], b.tiy[l], b.tiz[l]}, {b.tjx[l], b.tjy[l], b.tjz[l]}}};
        }
    }
}

}  // namespace sdem::detail
