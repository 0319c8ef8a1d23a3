#pragma once
// The force loop's last pass over a batch: each touching pair's force and torque added to both
// of its grains, in batch order (so every grain receives its contributions in list order, for
// any thread count). The owner gets F and -R_i (n x F_t), the partner -F and -R_j (n x F_t).
//
// Two implementations with the same bytes: a portable one, field by field, and one with
// AVX-512 that transposes eight pairs' results into eight rows and adds each row to a grain's
// 64-byte load record in one vector operation (multiply by (1, 1, 1, -R, -R, -R) or
// (-1, -1, -1, -R, -R, -R), then add: x - y is x + (-y) and -(R y) is (-R) y exactly, so each
// lane is the scalar sum to the bit; -ffp-contract=off keeps the multiply and the add apart).
#include <algorithm>
#include <cstdint>

#include "core/particles.hpp"
#include "engine/transpose8.hpp"

namespace intrude {

// A batch's results: the force on the owner, n x F_t, the pair's grains and radii.
struct PairLoads {
  const double *fx, *fy, *fz;           // N
  const double *nx_ft_x, *nx_ft_y, *nx_ft_z;  // N
  const std::uint32_t *owner, *partner;
  const double *radius_i, *radius_j;    // m
};

// How far ahead the partners' records are asked for (the owners run in order).
inline constexpr std::uint32_t kLoadsAhead = 16;

inline void sum_loads_portable(GrainLoad* load, const PairLoads& in, std::uint32_t m) {
  for (std::uint32_t c = 0; c < m; ++c) {
    __builtin_prefetch(&load[in.partner[std::min(c + kLoadsAhead, m - 1)]], 1);
    GrainLoad& a = load[in.owner[c]];
    GrainLoad& b = load[in.partner[c]];
    const double ri = in.radius_i[c], rj = in.radius_j[c];
    a.fx += in.fx[c]; a.fy += in.fy[c]; a.fz += in.fz[c];
    a.tx -= ri * in.nx_ft_x[c]; a.ty -= ri * in.nx_ft_y[c]; a.tz -= ri * in.nx_ft_z[c];
    b.fx -= in.fx[c]; b.fy -= in.fy[c]; b.fz -= in.fz[c];
    b.tx -= rj * in.nx_ft_x[c]; b.ty -= rj * in.nx_ft_y[c]; b.tz -= rj * in.nx_ft_z[c];
  }
}

#ifdef INTRUDE_TRANSPOSE8_AVX512
// The batch's arrays have room past m (kScreenSlack): the last group's extra lanes are read,
// transposed and never added.
inline void sum_loads_avx512(GrainLoad* load, const PairLoads& in, std::uint32_t m) {
  static_assert(sizeof(GrainLoad) == 64 && alignof(GrainLoad) == 64);
  constexpr __mmask8 kTorque = 0x38;
  const __m512d owner_base = _mm512_setr_pd(1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0);
  const __m512d partner_base = _mm512_setr_pd(-1.0, -1.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0);
  const __m512d zero = _mm512_setzero_pd();
  for (std::uint32_t c = 0; c < m; c += 8) {
    for (std::uint32_t a = c + kLoadsAhead, a_end = std::min(a + 8, m); a < a_end; ++a) __builtin_prefetch(&load[in.partner[a]], 1);
    const __m512d column[8] = {_mm512_loadu_pd(in.fx + c),      _mm512_loadu_pd(in.fy + c),      _mm512_loadu_pd(in.fz + c),
                               _mm512_loadu_pd(in.nx_ft_x + c), _mm512_loadu_pd(in.nx_ft_y + c), _mm512_loadu_pd(in.nx_ft_z + c),
                               zero, zero};
    __m512d row[8];
    transpose8(column, row);
    const std::uint32_t n = std::min<std::uint32_t>(8, m - c);
    for (std::uint32_t l = 0; l < n; ++l) {
      double* a = &load[in.owner[c + l]].fx;
      double* b = &load[in.partner[c + l]].fx;
      const __m512d owner_scale = _mm512_mask_mov_pd(owner_base, kTorque, _mm512_set1_pd(-in.radius_i[c + l]));
      const __m512d partner_scale = _mm512_mask_mov_pd(partner_base, kTorque, _mm512_set1_pd(-in.radius_j[c + l]));
      _mm512_store_pd(a, _mm512_add_pd(_mm512_load_pd(a), _mm512_mul_pd(row[l], owner_scale)));
      _mm512_store_pd(b, _mm512_add_pd(_mm512_load_pd(b), _mm512_mul_pd(row[l], partner_scale)));
    }
  }
}
#endif

inline void sum_loads(GrainLoad* load, const PairLoads& in, std::uint32_t m) {
#ifdef INTRUDE_TRANSPOSE8_AVX512
  sum_loads_avx512(load, in, m);
#else
  sum_loads_portable(load, in, m);
#endif
}

}  // namespace intrude
