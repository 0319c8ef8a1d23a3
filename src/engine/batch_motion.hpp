#pragma once
// The second step of the force loop's batch, before the contact law: for each touching pair
// of the batch, what the law needs of the two grains' motion (relative velocity, the sum of
// their surface spins w r, the radius sum, the effective radius and mass), laid out
// contiguously so that the law's vectorised loop reads no grain data itself.
//
// The grains' records (GrainMotion, core/particles.hpp, one cache line each) are read whole: with AVX-512, eight
// pairs at a time, the eight records of each side transposed in registers; a gather per field
// instead costs eight scattered loads per field and was most of the law's time.
#include <cstdint>

#include "contact/effective_pair.hpp"
#include "core/particles.hpp"
#include "engine/contact_batch.hpp"
#include "engine/transpose8.hpp"

#ifdef INTRUDE_TRANSPOSE8_AVX512
#define INTRUDE_BATCH_MOTION_AVX512 1
#endif

namespace intrude {

// How far ahead the partners' records are asked for (in-process A/B on the 104k bed: 0.94 of
// the time at 8 and 16 pairs, 0.92-0.935 at 32, 0.92 at 64).
inline constexpr std::uint32_t kMotionAhead = 32;

struct PairMotion {
  double *dvx, *dvy, *dvz;           // v_i - v_j, m/s
  double *sx, *sy, *sz;              // w_i r_i + w_j r_j, m/s
  double *radius_i, *radius_j;       // m
  double *radius_sum;                // r_i + r_j, m
  double *effective_radius;          // r_i r_j / (r_i + r_j), m
  double *effective_mass;            // m_i m_j / (m_i + m_j), kg
};

// Each output array has room for n rounded up to a multiple of 8 (the vector version stores
// whole vectors).
inline void batch_motion_portable(const GrainMotion* motion, const std::uint32_t* owner, const std::uint32_t* partner,
                                  std::uint32_t n, const PairMotion& out) {
  for (std::uint32_t c = 0; c < n; ++c) {
    __builtin_prefetch(&motion[partner[std::min(c + kMotionAhead, n - 1)]]);
    const GrainMotion& a = motion[owner[c]];
    const GrainMotion& b = motion[partner[c]];
    out.dvx[c] = a.vx - b.vx; out.dvy[c] = a.vy - b.vy; out.dvz[c] = a.vz - b.vz;
    out.sx[c] = a.wx * a.radius + b.wx * b.radius;
    out.sy[c] = a.wy * a.radius + b.wy * b.radius;
    out.sz[c] = a.wz * a.radius + b.wz * b.radius;
    const double radius_sum = a.radius + b.radius;
    out.radius_i[c] = a.radius; out.radius_j[c] = b.radius;
    out.radius_sum[c] = radius_sum;
    out.effective_radius[c] = effective_radius(a.radius, b.radius);
    out.effective_mass[c] = effective_mass(a.mass, b.mass);
  }
}

#ifdef INTRUDE_BATCH_MOTION_AVX512
// GCC 12 warns about the intrinsics' own undefined upper lanes (its bug 105593).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// The eight records of `index` as eight columns (field f of the eight records in column f).
struct MotionColumns {
  __m512d field[8];
};
inline MotionColumns transpose_records(const GrainMotion* motion, const std::uint32_t (&index)[8]) {
  __m512d row[8];
  for (int r = 0; r < 8; ++r) row[r] = _mm512_load_pd(&motion[index[r]].vx);
  MotionColumns c;
  transpose8(row, c.field);
  return c;
}

inline void batch_motion_avx512(const GrainMotion* motion, const std::uint32_t* owner, const std::uint32_t* partner,
                                std::uint32_t n, const PairMotion& out) {
  static_assert(sizeof(GrainMotion) == 64 && alignof(GrainMotion) == 64);
  for (std::uint32_t c = 0; c < n; c += 8) {
    // The partners' records are the scattered loads: asked for ahead.
    for (std::uint32_t a = c + kMotionAhead, a_end = std::min(a + 8, n); a < a_end; ++a) __builtin_prefetch(&motion[partner[a]]);
    // Lanes past the end repeat the last pair (their results land in the output's slack).
    std::uint32_t i[8], j[8];
    for (std::uint32_t l = 0; l < 8; ++l) {
      const std::uint32_t e = std::min(c + l, n - 1);
      i[l] = owner[e];
      j[l] = partner[e];
    }
    const MotionColumns a = transpose_records(motion, i), b = transpose_records(motion, j);
    _mm512_storeu_pd(out.dvx + c, _mm512_sub_pd(a.field[0], b.field[0]));
    _mm512_storeu_pd(out.dvy + c, _mm512_sub_pd(a.field[1], b.field[1]));
    _mm512_storeu_pd(out.dvz + c, _mm512_sub_pd(a.field[2], b.field[2]));
    // w r of each side, then their sum.
    for (int d = 0; d < 3; ++d) {
      const __m512d spin = _mm512_add_pd(_mm512_mul_pd(a.field[3 + d], a.field[6]), _mm512_mul_pd(b.field[3 + d], b.field[6]));
      _mm512_storeu_pd((d == 0 ? out.sx : d == 1 ? out.sy : out.sz) + c, spin);
    }
    const __m512d radius_sum = _mm512_add_pd(a.field[6], b.field[6]);
    _mm512_storeu_pd(out.radius_i + c, a.field[6]);
    _mm512_storeu_pd(out.radius_j + c, b.field[6]);
    _mm512_storeu_pd(out.radius_sum + c, radius_sum);
    _mm512_storeu_pd(out.effective_radius + c, effective_radius(a.field[6], b.field[6]));
    _mm512_storeu_pd(out.effective_mass + c, effective_mass(a.field[7], b.field[7]));
  }
}
#pragma GCC diagnostic pop
#endif

inline void batch_motion(const GrainMotion* motion, const std::uint32_t* owner, const std::uint32_t* partner,
                         std::uint32_t n, const PairMotion& out) {
#ifdef INTRUDE_BATCH_MOTION_AVX512
  batch_motion_avx512(motion, owner, partner, n, out);
#else
  batch_motion_portable(motion, owner, partner, n, out);
#endif
}

}  // namespace intrude
