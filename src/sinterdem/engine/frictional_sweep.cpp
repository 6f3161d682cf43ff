#include "sinterdem/engine/frictional_sweep.hpp"

#include <algorithm>
#include <atomic>
#include <stdexcept>

#if defined(__AVX512F__) && defined(__AVX512VL__) && defined(__AVX512BW__) && defined(__AVX512DQ__) && \
    defined(__BMI2__)
#define SDEM_FRICTIONAL_SWEEP 1
// GCC 12's AVX-512 intrinsics start some results from _mm512_undefined_pd() (`__m512d __Y = __Y`),
// which -Wmaybe-uninitialized (at -O1 -Wuninitialized) reports once inlined; it is never read.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#include <immintrin.h>
#else
#define SDEM_FRICTIONAL_SWEEP 0
#endif

namespace sdem {

namespace {
std::atomic<bool> sweep_enabled{true};
}

namespace detail {
void enable_frictional_sweep(bool on) { sweep_enabled.store(on); }
}  // namespace detail

bool frictional_sweep_available() { return SDEM_FRICTIONAL_SWEEP && sweep_enabled.load(std::memory_order_relaxed); }

#if SDEM_FRICTIONAL_SWEEP
static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 arrays are read as rows of doubles");

namespace {

// Rows r[0..7], each [a, b, c, d] of one pair, into the four vectors a[0..7], ..., d[0..7].
inline void transpose_8x4(const __m256d r[8], __m512d& a, __m512d& b, __m512d& c, __m512d& d) {
    const __m512d z0 = _mm512_insertf64x4(_mm512_castpd256_pd512(r[0]), r[2], 1);
    const __m512d z1 = _mm512_insertf64x4(_mm512_castpd256_pd512(r[1]), r[3], 1);
    const __m512d z2 = _mm512_insertf64x4(_mm512_castpd256_pd512(r[4]), r[6], 1);
    const __m512d z3 = _mm512_insertf64x4(_mm512_castpd256_pd512(r[5]), r[7], 1);
    const __m512d t0 = _mm512_unpacklo_pd(z0, z1);  // a0 a1 c0 c1 a2 a3 c2 c3
    const __m512d t1 = _mm512_unpackhi_pd(z0, z1);  // b0 b1 d0 d1 b2 b3 d2 d3
    const __m512d t2 = _mm512_unpacklo_pd(z2, z3);  // a4 a5 c4 c5 a6 a7 c6 c7
    const __m512d t3 = _mm512_unpackhi_pd(z2, z3);  // b4 b5 d4 d5 b6 b7 d6 d7
    a = _mm512_shuffle_f64x2(t0, t2, _MM_SHUFFLE(2, 0, 2, 0));
    c = _mm512_shuffle_f64x2(t0, t2, _MM_SHUFFLE(3, 1, 3, 1));
    b = _mm512_shuffle_f64x2(t1, t3, _MM_SHUFFLE(2, 0, 2, 0));
    d = _mm512_shuffle_f64x2(t1, t3, _MM_SHUFFLE(3, 1, 3, 1));
}

// Eight vectors r[0..7] into eight rows: row l is r[0][l], ..., r[7][l].
inline void transpose_8x8(const __m512d r[8], __m512d row[8]) {
    __m512d t[8], u[8];
    for (int q = 0; q < 4; ++q) {
        t[2 * q] = _mm512_unpacklo_pd(r[2 * q], r[2 * q + 1]);      // lanes 0, 2, 4, 6 of the two
        t[2 * q + 1] = _mm512_unpackhi_pd(r[2 * q], r[2 * q + 1]);  // lanes 1, 3, 5, 7
    }
    for (int h = 0; h < 2; ++h)      // inputs 0-3 and 4-7
        for (int o = 0; o < 2; ++o) {  // even and odd lanes
            const __m512d a = t[4 * h + o], b = t[4 * h + 2 + o];
            u[4 * h + o] = _mm512_shuffle_f64x2(a, b, _MM_SHUFFLE(2, 0, 2, 0));      // lanes o, 4 + o
            u[4 * h + 2 + o] = _mm512_shuffle_f64x2(a, b, _MM_SHUFFLE(3, 1, 3, 1));  // lanes 2 + o, 6 + o
        }
    for (int q = 0; q < 4; ++q) {  // u[q] holds lanes (q % 2) + 2 (q / 2) and 4 more
        const int lane = (q % 2) + 2 * (q / 2);
        row[lane] = _mm512_shuffle_f64x2(u[q], u[4 + q], _MM_SHUFFLE(2, 0, 2, 0));
        row[lane + 4] = _mm512_shuffle_f64x2(u[q], u[4 + q], _MM_SHUFFLE(3, 1, 3, 1));
    }
}

inline __m512i lanes(const long long (&e)[8]) { return _mm512_loadu_si512(e); }

// Eight Vec3 in a row (24 doubles in three vectors) into their x, y and z components.
inline void deinterleave3(__m512d p, __m512d q, __m512d r, __m512d& x, __m512d& y, __m512d& z) {
    static constexpr long long ix[8] = {0, 3, 6, 9, 12, 15, 0, 0}, rx[8] = {0, 0, 0, 0, 0, 0, 2, 5};
    static constexpr long long iy[8] = {1, 4, 7, 10, 13, 0, 0, 0}, ry[8] = {0, 0, 0, 0, 0, 0, 3, 6};
    static constexpr long long iz[8] = {2, 5, 8, 11, 14, 0, 0, 0}, rz[8] = {0, 0, 0, 0, 0, 1, 4, 7};
    x = _mm512_mask_permutexvar_pd(_mm512_permutex2var_pd(p, lanes(ix), q), 0xC0, lanes(rx), r);
    y = _mm512_mask_permutexvar_pd(_mm512_permutex2var_pd(p, lanes(iy), q), 0xE0, lanes(ry), r);
    z = _mm512_mask_permutexvar_pd(_mm512_permutex2var_pd(p, lanes(iz), q), 0xE0, lanes(rz), r);
}

// The inverse: x, y and z of eight Vec3 into 24 doubles in a row.
inline void interleave3(__m512d x, __m512d y, __m512d z, __m512d& p, __m512d& q, __m512d& r) {
    static constexpr long long ip[8] = {0, 8, 0, 1, 9, 0, 2, 10}, zp[8] = {0, 0, 0, 0, 0, 1, 0, 0};
    static constexpr long long iq[8] = {0, 3, 11, 0, 4, 12, 0, 5}, zq[8] = {2, 0, 0, 3, 0, 0, 4, 0};
    static constexpr long long ir[8] = {13, 0, 6, 14, 0, 7, 15, 0}, zr[8] = {0, 5, 0, 0, 6, 0, 0, 7};
    p = _mm512_mask_permutexvar_pd(_mm512_permutex2var_pd(x, lanes(ip), y), 0x24, lanes(zp), z);
    q = _mm512_mask_permutexvar_pd(_mm512_permutex2var_pd(x, lanes(iq), y), 0x49, lanes(zq), z);
    r = _mm512_mask_permutexvar_pd(_mm512_permutex2var_pd(x, lanes(ir), y), 0x92, lanes(zr), z);
}

// The 24-bit mask of the doubles of the Vec3 whose lanes are set in m (each bit three times).
inline std::uint32_t triple(std::uint32_t m) { return _pdep_u32(m, 0x249249u) * 7u; }

inline __m256d load3(const Vec3& a) { return _mm256_maskz_loadu_pd(0x7, &a.x); }

// The first `count` (1 to 8) of the Vec3 at src, as x, y and z vectors (lanes past count are 0).
inline void load_vec3s(const Vec3* src, int count, __m512d& x, __m512d& y, __m512d& z) {
    const auto* a = reinterpret_cast<const double*>(src);
    if (count == 8) {
        deinterleave3(_mm512_loadu_pd(a), _mm512_loadu_pd(a + 8), _mm512_loadu_pd(a + 16), x, y, z);
        return;
    }
    const std::uint32_t m24 = triple((1u << count) - 1u);
    deinterleave3(_mm512_maskz_loadu_pd(static_cast<__mmask8>(m24), a),
                  _mm512_maskz_loadu_pd(static_cast<__mmask8>(m24 >> 8), a + 8),
                  _mm512_maskz_loadu_pd(static_cast<__mmask8>(m24 >> 16), a + 16), x, y, z);
}

// x, y and z of eight Vec3 into dst[0..7], only those whose lane is set in m.
inline void store_vec3s(Vec3* dst, __mmask8 m, __m512d x, __m512d y, __m512d z) {
    __m512d p, q, r;
    interleave3(x, y, z, p, q, r);
    const std::uint32_t m24 = triple(m);
    auto* a = reinterpret_cast<double*>(dst);
    _mm512_mask_storeu_pd(a, static_cast<__mmask8>(m24), p);
    _mm512_mask_storeu_pd(a + 8, static_cast<__mmask8>(m24 >> 8), q);
    _mm512_mask_storeu_pd(a + 16, static_cast<__mmask8>(m24 >> 16), r);
}

}  // namespace

void sweep_frictional_pairs(const FrictionalSweep& s, FrictionalBatch& b, std::uint32_t k_begin,
                            std::uint32_t k_end, std::uint32_t late_from, double dt) {
    constexpr int kLanes = 8, kGroups = FrictionalBatch::kSize / kLanes;
    static_assert(FrictionalBatch::kSize % kLanes == 0);
    // The periodic shifts as rows of four, for aligned loads.
    alignas(32) double shift[kPeriodicImages][4];
    for (int m = 0; m < kPeriodicImages; ++m) _mm256_store_pd(shift[m], load3(s.shift[m]));
    for (std::uint32_t k0 = k_begin; k0 < k_end; k0 += FrictionalBatch::kSize) {
        const int nb = static_cast<int>(std::min<std::uint32_t>(FrictionalBatch::kSize, k_end - k0));
        // The next batch's partners, asked for a batch ahead: their rows (in the next layer, beyond
        // what the hardware prefetcher follows) and their sums (for writing). 5-8 % a step on two
        // threads, whose sweeps share the cache and memory below the cores' own; none lost on one.
        for (std::uint32_t k = k0 + FrictionalBatch::kSize,
                           e = std::min<std::uint32_t>(k_end, k0 + 2 * FrictionalBatch::kSize);
             k < e; ++k) {
            const char* row = reinterpret_cast<const char*>(&s.kin[s.partner[k]]);  // 96 bytes: two lines
            __builtin_prefetch(row, 0, 3);
            __builtin_prefetch(row + 64, 0, 3);
            __builtin_prefetch(s.sums[s.partner[k]].v, 1, 3);
        }
        std::uint32_t touch = 0;
        for (int g = 0; g * kLanes < nb; ++g) {
            const int l0 = g * kLanes, nv = std::min(kLanes, nb - l0);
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
            const __m512d dist2 =
                _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)), _mm512_mul_pd(dz, dz));
            const __m512d rsum = _mm512_add_pd(ri, rj);
            const __mmask8 touching = _mm512_cmp_pd_mask(dist2, _mm512_mul_pd(rsum, rsum), _CMP_NGE_UQ) & valid;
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
        evaluate_frictional_batch(b, dt);
        // Stores of the touching pairs: whether they touch, history, and (store_forces) force and normal
        // elastic force.
        for (int g = 0; g < kGroups && g * kLanes < nb; ++g) {
            const int l0 = g * kLanes, nv = std::min(kLanes, nb - l0);
            const std::uint32_t kg = k0 + l0;
            const auto valid = static_cast<__mmask8>((1u << nv) - 1u);
            const auto touching = static_cast<__mmask8>(touch >> l0);
            _mm_mask_storeu_epi8(s.touching + kg, valid, _mm_maskz_set1_epi8(touching, 1));
            store_vec3s(s.tangential + kg, touching, _mm512_load_pd(b.hx + l0), _mm512_load_pd(b.hy + l0),
                        _mm512_load_pd(b.hz + l0));
            if (!s.store_forces) continue;
            store_vec3s(s.force + kg, touching, _mm512_load_pd(b.fx + l0), _mm512_load_pd(b.fy + l0),
                        _mm512_load_pd(b.fz + l0));
            _mm512_mask_storeu_pd(s.normal_elastic + kg, touching, _mm512_load_pd(b.fe + l0));
        }
        // Each pair's row for its i (F, T_i) and for its j (-F, T_j), then the sums, in pair order,
        // of the touching pairs only: x + (-F) is x - F to the bit.
        alignas(64) double row_i[FrictionalBatch::kSize][8], row_j[FrictionalBatch::kSize][8];  // not zero-filled
        const __m512d zero = _mm512_setzero_pd(), sign = _mm512_set1_pd(-0.0);
        for (int g = 0; g < kGroups && g * kLanes < nb; ++g) {
            const int l0 = g * kLanes;
            const __m512d fx = _mm512_load_pd(b.fx + l0), fy = _mm512_load_pd(b.fy + l0), fz = _mm512_load_pd(b.fz + l0);
            const __m512d on_i[8] = {fx, fy, fz, zero, _mm512_load_pd(b.tix + l0), _mm512_load_pd(b.tiy + l0),
                                     _mm512_load_pd(b.tiz + l0), zero};
            const __m512d on_j[8] = {_mm512_xor_pd(fx, sign), _mm512_xor_pd(fy, sign), _mm512_xor_pd(fz, sign), zero,
                                     _mm512_load_pd(b.tjx + l0), _mm512_load_pd(b.tjy + l0),
                                     _mm512_load_pd(b.tjz + l0), zero};
            __m512d rows[8];
            transpose_8x8(on_i, rows);
            for (int p = 0; p < kLanes; ++p) _mm512_store_pd(row_i[l0 + p], rows[p]);
            transpose_8x8(on_j, rows);
            for (int p = 0; p < kLanes; ++p) _mm512_store_pd(row_j[l0 + p], rows[p]);
        }
        // The owner's sum stays in a register over the run of its pairs (the pairs are listed by
        // owner): loaded by a select (not a branch, which would be as good as random) for a new owner
        // and stored at the run's last touching pair; the pairs before it store to a scratch row, so
        // that no load of an owner's row waits for a store to it and a run adds in registers. No
        // pair writes an owner's row as a partner during the owner's run (j > i).
        alignas(64) double scratch[8];
        __m512d acc = _mm512_setzero_pd();
        std::uint32_t held = ~std::uint32_t{0};
        for (std::uint32_t m = touch; m != 0;) {
            const int l = __builtin_ctz(m);
            m &= m - 1;
            const std::uint32_t k = k0 + static_cast<std::uint32_t>(l), i = s.owner[k], j = s.partner[k];
            const bool last = m == 0 || s.owner[k0 + static_cast<std::uint32_t>(__builtin_ctz(m))] != i;
            double* si = s.sums[i].v;
            acc = _mm512_mask_blend_pd(_cvtu32_mask8(i == held ? 0u : 0xFFu), acc, _mm512_load_pd(si));
            held = i;
            acc = _mm512_add_pd(acc, _mm512_load_pd(row_i[l]));
            _mm512_store_pd(last ? si : scratch, acc);
            if (j >= late_from) {
                s.torque_late[k] = {b.tjx[l], b.tjy[l], b.tjz[l]};
                s.force[k] = {b.fx[l], b.fy[l], b.fz[l]};
                continue;
            }
            double* sj = s.sums[j].v;
            _mm512_store_pd(sj, _mm512_add_pd(_mm512_load_pd(sj), _mm512_load_pd(row_j[l])));
        }
    }
}

#else

void sweep_frictional_pairs(const FrictionalSweep&, FrictionalBatch&, std::uint32_t, std::uint32_t, std::uint32_t,
                            double) {
    throw std::logic_error("sweep_frictional_pairs: not in this build (no AVX-512)");
}

#endif

}  // namespace sdem
