#pragma once
// An 8 x 8 transpose of doubles in AVX-512 registers: eight 64-byte records (one a register)
// into their eight fields (one a register), or back. The force loop's passes use it where they
// move between a grain's record and a batch's columns: the contact law's motion records
// (batch_motion.hpp), the loads' sums (sum_loads.hpp) and the drift's velocity columns
// (engine_integrator.cpp).
// Shuffles only, so the values are moved, never rounded.
#if defined(__AVX512F__)
#include <immintrin.h>
#define INTRUDE_TRANSPOSE8_AVX512 1

namespace intrude {

// GCC 12 warns about the intrinsics' own undefined upper lanes (its bug 105593).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// out[f] lane r = in[r] lane f.
inline void transpose8(const __m512d (&in)[8], __m512d (&out)[8]) {
  // Pairs of rows interleaved, then 128-bit lanes regrouped twice.
  __m512d a[8], b[8];
  for (int r = 0; r < 8; r += 2) {
    a[r] = _mm512_unpacklo_pd(in[r], in[r + 1]);      // fields 0 2 4 6 of rows r, r+1
    a[r + 1] = _mm512_unpackhi_pd(in[r], in[r + 1]);  // fields 1 3 5 7
  }
  // b[0..3]: rows 0-3; b[4..7]: rows 4-7. Lanes (0, 2) and (1, 3) of two interleaved pairs.
  for (int half = 0; half < 2; ++half) {
    const int o = 4 * half;
    b[o + 0] = _mm512_shuffle_f64x2(a[o + 0], a[o + 2], _MM_SHUFFLE(2, 0, 2, 0));  // fields 0, 4
    b[o + 1] = _mm512_shuffle_f64x2(a[o + 0], a[o + 2], _MM_SHUFFLE(3, 1, 3, 1));  // fields 2, 6
    b[o + 2] = _mm512_shuffle_f64x2(a[o + 1], a[o + 3], _MM_SHUFFLE(2, 0, 2, 0));  // fields 1, 5
    b[o + 3] = _mm512_shuffle_f64x2(a[o + 1], a[o + 3], _MM_SHUFFLE(3, 1, 3, 1));  // fields 3, 7
  }
  out[0] = _mm512_shuffle_f64x2(b[0], b[4], _MM_SHUFFLE(2, 0, 2, 0));
  out[4] = _mm512_shuffle_f64x2(b[0], b[4], _MM_SHUFFLE(3, 1, 3, 1));
  out[2] = _mm512_shuffle_f64x2(b[1], b[5], _MM_SHUFFLE(2, 0, 2, 0));
  out[6] = _mm512_shuffle_f64x2(b[1], b[5], _MM_SHUFFLE(3, 1, 3, 1));
  out[1] = _mm512_shuffle_f64x2(b[2], b[6], _MM_SHUFFLE(2, 0, 2, 0));
  out[5] = _mm512_shuffle_f64x2(b[2], b[6], _MM_SHUFFLE(3, 1, 3, 1));
  out[3] = _mm512_shuffle_f64x2(b[3], b[7], _MM_SHUFFLE(2, 0, 2, 0));
  out[7] = _mm512_shuffle_f64x2(b[3], b[7], _MM_SHUFFLE(3, 1, 3, 1));
}
#pragma GCC diagnostic pop

}  // namespace intrude
#endif
