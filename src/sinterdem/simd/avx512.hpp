// Building blocks of the kernels built for AVX-512 (files named *_avx512.cpp, isa.hpp): row and
// column transposes, Vec3 arrays as x, y and z vectors, masks. Only such files include this
// header. Its functions have internal linkage (an unnamed namespace): each kernel file gets its
// own copy, and none can stand in for code of another instruction set (README.md).
#pragma once

#if !(defined(__AVX512F__) && defined(__AVX512VL__) && defined(__AVX512BW__) && defined(__AVX512DQ__) && \
      defined(__BMI2__))
#error "simd/avx512.hpp belongs in files built for AVX-512 (*_avx512.cpp, cmake/SinterdemIsa.cmake)"
#endif

// GCC 12's AVX-512 intrinsics start some results from _mm512_undefined_pd() (`__m512d __Y = __Y`),
// which -Wmaybe-uninitialized (at -O1 -Wuninitialized) reports once inlined; it is never read.
// Off for the rest of the including file, which is an AVX-512 kernel.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#include <immintrin.h>

#include <cstdint>

#include "sinterdem/core/vec3.hpp"

namespace sdem::simd::avx512 {
namespace {

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 arrays are read as rows of doubles");

// The mask of the first `count` lanes of eight (all eight from eight on).
inline __mmask8 first_lanes(std::uint32_t count) {
    return static_cast<__mmask8>(count >= 8 ? 0xFFu : (1u << count) - 1u);
}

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

inline __m512i lanes(const long long (&e)[8]) {
    return _mm512_loadu_si512(e);
}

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
inline std::uint32_t triple(std::uint32_t m) {
    return _pdep_u32(m, 0x249249u) * 7u;
}

// A Vec3 as the first three lanes of four (the fourth 0).
inline __m256d load3(const Vec3& a) {
    return _mm256_maskz_loadu_pd(0x7, &a.x);
}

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

// The smaller of two counts (std::min would be a template shared with other files).
inline std::uint32_t min_u32(std::uint32_t a, std::uint32_t b) {
    return b < a ? b : a;
}
inline int min_int(int a, int b) {
    return b < a ? b : a;
}

}  // namespace
}  // namespace sdem::simd::avx512
