#pragma once
// The force loop's first pass over a chunk of pair-list entries: which pairs touch. Each
// entry's separation is computed from the two grains' packed records (minimum image along
// periodic axes, core/domain.hpp), and the touching entries are compacted, in list order, into the batch
// (owner, partner, entry, separation), which the contact law then runs over.
//
// Two implementations that give identical batches: one with AVX-512 that screens eight entries
// at a time and compacts them with compress instructions, and a portable one. The force loop
// spends much of its time here, screening near misses: the side-by-side bed has 3.3 near-list
// entries per grain (4.7 in the Verlet list) and 0.5-1.5 contacts.
#include <cmath>
#include <cstdint>

#if defined(__AVX512F__) && defined(__AVX512VL__)
#include <immintrin.h>
#define INTRUDE_SCREEN_AVX512 1
#endif

#include "core/domain.hpp"
#include "engine/contact_batch.hpp"

namespace intrude {

// What the screening reads: the grains' packed records, the list entries [begin, end) with
// their partners and their owners' places in the chunk, and the box's periodic lengths (0
// along a bounded axis, so that the minimum-image correction vanishes there).
struct ScreenInput {
  const PositionRadius* packed;
  const std::uint32_t* other;
  const std::uint8_t* owner_in_chunk;
  std::uint32_t chunk;  // the chunk's first grain
  std::uint32_t begin, end;
  MinimumImage image;
  // A touching pair is too deep when r^2 < deep_pair (r_i + r_j)^2 (0: never).
  double deep_pair;
  // An array with one record of `stride` bytes per list entry that the caller reads next
  // (the springs): its lines are asked for ahead of the screening, or none if null.
  const char* prefetch_records = nullptr;
  std::uint32_t prefetch_stride = 0;
};

// Where the touching entries go; each array has room for end - begin + kScreenSlack entries,
// as the vector version writes whole vectors past the last kept entry.
struct ScreenOutput {
  std::uint32_t* owner;
  std::uint32_t* partner;
  std::uint32_t* entry;
  double *dx, *dy, *dz;
};

inline constexpr std::uint32_t kScreenSlack = 8;

struct ScreenResult {
  std::uint32_t touching = 0;
  bool too_deep = false;
};

// The partner's record is the loop's one scattered load: it is asked for this many entries
// ahead (the distance chosen by measurement: docs/performance.md, "Tuning constants").
inline constexpr std::uint32_t kScreenPrefetchAhead = 32;

inline ScreenResult screen_pairs_portable(const ScreenInput& in, const ScreenOutput& out) {
  std::uint32_t m = 0;
  unsigned too_deep = 0;
  for (std::uint32_t k = in.begin; k < in.end; ++k) {
    const std::uint32_t i = in.chunk + in.owner_in_chunk[k];
    const std::uint32_t j = in.other[k];
    __builtin_prefetch(&in.packed[in.other[std::min(k + kScreenPrefetchAhead, in.end - 1)]]);
    if (in.prefetch_records != nullptr) {
      __builtin_prefetch(in.prefetch_records + std::size_t{k + kScreenPrefetchAhead} * in.prefetch_stride);
    }
    const PositionRadius gi = in.packed[i];
    const PositionRadius gj = in.packed[j];
    // The same operations, fused the same way, as the vector version.
    double dx = gi.x - gj.x, dy = gi.y - gj.y, dz = gi.z - gj.z;
    dx = MinimumImage::along(dx, in.image.lx, in.image.inv_lx);
    dy = MinimumImage::along(dy, in.image.ly, in.image.inv_ly);
    dz = MinimumImage::along(dz, in.image.lz, in.image.inv_lz);
    const double rsq = std::fma(dz, dz, std::fma(dy, dy, dx * dx));
    const double radius_sum = gi.radius + gj.radius;
    const double radius_sum2 = radius_sum * radius_sum;
    // Written always and kept by advancing the count: touching and not touching alternate
    // unpredictably along the list, so a branch would be mispredicted often.
    const unsigned touch = rsq < radius_sum2 ? 1u : 0u;
    out.owner[m] = i; out.partner[m] = j; out.entry[m] = k;
    out.dx[m] = dx; out.dy[m] = dy; out.dz[m] = dz;
    m += touch;
    too_deep |= touch & static_cast<unsigned>(rsq < in.deep_pair * radius_sum2);
  }
  return {m, too_deep != 0};
}

#ifdef INTRUDE_SCREEN_AVX512
// GCC 12 warns about the intrinsics' own undefined upper lanes (its bug 105593).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// Eight 32-byte records (x, y, z, radius) into four vectors of eight: two loads per vector
// register, then unpacks and two-source permutes. On this machine that is faster than four
// gathers.
struct Columns {
  __m512d x, y, z, radius;
};
inline Columns load_columns(const PositionRadius* packed, const std::uint32_t (&index)[8]) {
  auto pair = [&](int a, int b) {
    return _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_load_pd(&packed[index[a]].x)),
                              _mm256_load_pd(&packed[index[b]].x), 1);
  };
  const __m512d t0 = pair(0, 4), t1 = pair(1, 5), t2 = pair(2, 6), t3 = pair(3, 7);
  const __m512d xz01 = _mm512_unpacklo_pd(t0, t1), yr01 = _mm512_unpackhi_pd(t0, t1);  // x0 x1 z0 z1 | x4 x5 z4 z5
  const __m512d xz23 = _mm512_unpacklo_pd(t2, t3), yr23 = _mm512_unpackhi_pd(t2, t3);
  const __m512i first = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
  const __m512i second = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
  return {_mm512_permutex2var_pd(xz01, first, xz23), _mm512_permutex2var_pd(yr01, first, yr23),
          _mm512_permutex2var_pd(xz01, second, xz23), _mm512_permutex2var_pd(yr01, second, yr23)};
}

inline ScreenResult screen_pairs_avx512(const ScreenInput& in, const ScreenOutput& out) {
  const MinimumImage& image = in.image;
  const __m512d lx = _mm512_set1_pd(image.lx), ly = _mm512_set1_pd(image.ly), lz = _mm512_set1_pd(image.lz);
  const __m512d inv_lx = _mm512_set1_pd(image.inv_lx), inv_ly = _mm512_set1_pd(image.inv_ly), inv_lz = _mm512_set1_pd(image.inv_lz);
  const __m512d deep_pair = _mm512_set1_pd(in.deep_pair);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  constexpr int kAsRint = _MM_FROUND_CUR_DIRECTION;
  auto minimum_image = [](__m512d d, __m512d length, __m512d inv_length) {
    return _mm512_fnmadd_pd(length, _mm512_roundscale_pd(_mm512_mul_pd(d, inv_length), kAsRint), d);
  };
  std::uint32_t m = 0;
  __mmask8 too_deep = 0;
  for (std::uint32_t k = in.begin; k < in.end; k += 8) {
    const std::uint32_t left = in.end - k;
    const __mmask8 valid = left >= 8 ? __mmask8(0xff) : static_cast<__mmask8>((1u << left) - 1u);
    for (std::uint32_t a = k + kScreenPrefetchAhead, a_end = std::min(a + 8, in.end); a < a_end; ++a) {
      __builtin_prefetch(&in.packed[in.other[a]]);
    }
    // The springs were 10 % of the step's time in cache misses without this (in-process A/B:
    // 0.89 with the lines asked for 32 entries ahead, 0.90 at 64, 0.905 at 128).
    if (in.prefetch_records != nullptr) {
      const char* ahead = in.prefetch_records + std::size_t{k + kScreenPrefetchAhead} * in.prefetch_stride;
      __builtin_prefetch(ahead);
      __builtin_prefetch(ahead + 64);
    }
    // Lanes past the end repeat the last entry; the mask drops them.
    std::uint32_t i[8], j[8];
    for (std::uint32_t l = 0; l < 8; ++l) {
      const std::uint32_t e = std::min(k + l, in.end - 1);
      i[l] = in.chunk + in.owner_in_chunk[e];
      j[l] = in.other[e];
    }
    const Columns gi = load_columns(in.packed, i), gj = load_columns(in.packed, j);
    const __m512d dx = minimum_image(_mm512_sub_pd(gi.x, gj.x), lx, inv_lx);
    const __m512d dy = minimum_image(_mm512_sub_pd(gi.y, gj.y), ly, inv_ly);
    const __m512d dz = minimum_image(_mm512_sub_pd(gi.z, gj.z), lz, inv_lz);
    const __m512d rsq = _mm512_fmadd_pd(dz, dz, _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dx, dx)));
    const __m512d radius_sum = _mm512_add_pd(gi.radius, gj.radius);
    const __m512d radius_sum2 = _mm512_mul_pd(radius_sum, radius_sum);
    const __mmask8 touch = _mm512_mask_cmp_pd_mask(valid, rsq, radius_sum2, _CMP_LT_OQ);
    too_deep |= _mm512_mask_cmp_pd_mask(touch, rsq, _mm512_mul_pd(deep_pair, radius_sum2), _CMP_LT_OQ);
    // Compressed in registers and stored whole (a compressing store to memory is slow on
    // some cores); the lanes past the kept ones are overwritten by the next group.
    const __m256i entry = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(k)), lane);
    // The indices again as vectors, loaded from the lists: reloading them from i and j just
    // stored stalls on store forwarding (4 % of the time). Lanes past the end are masked off.
    const __m256i vi = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(in.chunk)),
                                        _mm256_cvtepu8_epi32(_mm_maskz_loadu_epi8(valid, in.owner_in_chunk + k)));
    const __m256i vj = _mm256_maskz_loadu_epi32(valid, in.other + k);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out.owner + m), _mm256_maskz_compress_epi32(touch, vi));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out.partner + m), _mm256_maskz_compress_epi32(touch, vj));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out.entry + m), _mm256_maskz_compress_epi32(touch, entry));
    _mm512_storeu_pd(out.dx + m, _mm512_maskz_compress_pd(touch, dx));
    _mm512_storeu_pd(out.dy + m, _mm512_maskz_compress_pd(touch, dy));
    _mm512_storeu_pd(out.dz + m, _mm512_maskz_compress_pd(touch, dz));
    m += static_cast<std::uint32_t>(__builtin_popcount(touch));
  }
  return {m, too_deep != 0};
}
#pragma GCC diagnostic pop
#endif

inline ScreenResult screen_pairs(const ScreenInput& in, const ScreenOutput& out) {
#ifdef INTRUDE_SCREEN_AVX512
  return screen_pairs_avx512(in, out);
#else
  return screen_pairs_portable(in, out);
#endif
}

}  // namespace intrude
