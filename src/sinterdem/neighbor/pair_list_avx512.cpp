// The pair list's candidate test for AVX-512 (pair_candidates.hpp): eight candidates at a time,
// the same operations as the scalar test, the kept ones stored in order by a compress. Built for
// AVX-512 (cmake/SinterdemIsa.cmake); nothing with external linkage from a header here
// (src/sinterdem/simd/README.md).
#include "sinterdem/neighbor/pair_candidates.hpp"
#include "sinterdem/simd/avx512.hpp"

namespace sdem::detail {

using namespace simd::avx512;

std::size_t list_candidates_avx512(const CandidateScan& scan, std::uint32_t i, const CandidateRun* runs,
                                   int m, std::uint32_t* kept_j, std::uint8_t* kept_image, std::size_t used) {
    const double *const column_x = scan.column_x, *const column_y = scan.column_y,
                        *const column_z = scan.column_z, *const column_r = scan.column_r;
    const Vec3 xi = scan.x[i];
    const double ri = scan.radius[i], skin = scan.skin;
    for (int e = 0; e < m; ++e) {
        const Vec3 s = runs[e].shift;
        const std::uint8_t image = runs[e].image;
        const std::uint32_t end = runs[e].end;
        std::uint32_t j0 = runs[e].begin < i + 1 ? i + 1 : runs[e].begin;
        const __m512d sx = _mm512_set1_pd(s.x), sy = _mm512_set1_pd(s.y), sz = _mm512_set1_pd(s.z);
        const __m512d qx = _mm512_set1_pd(xi.x), qy = _mm512_set1_pd(xi.y), qz = _mm512_set1_pd(xi.z);
        const __m512d qr = _mm512_set1_pd(ri), sk = _mm512_set1_pd(skin);
        const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
        for (; j0 < end; j0 += 8) {
            const __mmask8 live = first_lanes(end - j0);
            const __m512d dx =
                _mm512_sub_pd(_mm512_add_pd(_mm512_maskz_loadu_pd(live, column_x + j0), sx), qx);
            const __m512d dy =
                _mm512_sub_pd(_mm512_add_pd(_mm512_maskz_loadu_pd(live, column_y + j0), sy), qy);
            const __m512d dz =
                _mm512_sub_pd(_mm512_add_pd(_mm512_maskz_loadu_pd(live, column_z + j0), sz), qz);
            const __m512d cut =
                _mm512_add_pd(_mm512_add_pd(qr, _mm512_maskz_loadu_pd(live, column_r + j0)), sk);
            const __m512d d2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                                             _mm512_mul_pd(dz, dz));
            const __mmask8 keep = _mm512_cmp_pd_mask(d2, _mm512_mul_pd(cut, cut), _CMP_LT_OQ) & live;
            const __m256i js = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(j0)), lane);
            _mm256_storeu_si256(reinterpret_cast<__m256i*>(kept_j + used),
                                _mm256_maskz_compress_epi32(keep, js));
            __builtin_memset(kept_image + used, image, 8);
            used += static_cast<std::size_t>(__builtin_popcount(keep));
        }
    }
    return used;
}

}  // namespace sdem::detail
