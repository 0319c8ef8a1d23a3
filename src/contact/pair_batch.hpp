#pragma once
// The batched force loop's kernel: a contact law over a batch of touching grain pairs, one loop
// the compiler vectorises. The loop is written once for every law; each law brings its
// per-pair evaluator (evaluate_components, on plain numbers and its own History), which is
// inlined into it, the law's branches becoming masks (the HOOMD-blue evaluator pattern).
//
// A free function with restrict parameters and the law by value: GCC vectorises it only when
// it can see that nothing aliases (restrict on local pointers and a law held by reference are
// not enough).
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace intrude {

// A law with a per-pair evaluator the batch kernel can take.
template <class Law>
concept PairEvaluator = requires(const Law& law, typename Law::History& h, double d, double& out) {
  law.evaluate_components(d, d, d, d, d, d, d, d, d, d, d, d, d, h, out, out, out, out, out, out, out);
};

// The pairs' separations (x_i - x_j, minimum image), relative velocities, spin sums (R_i w_i +
// R_j w_j), R_i + R_j, R* and m*; their histories in and out; the force on i and n x F_t out.
template <PairEvaluator Law>
void evaluate_pair_batch(const Law law, std::uint32_t n_contacts, double dt, const double* __restrict dvx,
                         const double* __restrict dvy, const double* __restrict dvz, const double* __restrict sx,
                         const double* __restrict sy, const double* __restrict sz, const double* __restrict radius_sum,
                         const double* __restrict effective_radius, const double* __restrict effective_mass,
                         const double* __restrict dx, const double* __restrict dy, const double* __restrict dz,
                         typename Law::History* __restrict history, double* __restrict fx, double* __restrict fy,
                         double* __restrict fz, double* __restrict tx, double* __restrict ty, double* __restrict tz) {
#pragma omp simd
  for (std::uint32_t c = 0; c < n_contacts; ++c) {
    // r from the separation again rather than a stored r^2: one store fewer per screened entry.
    // The screening may have rounded r^2 otherwise, so the overlap is clamped at 0 (a pair just
    // touching by an ulp would otherwise take the square root of a negative overlap).
    const double r = std::sqrt(dx[c] * dx[c] + dy[c] * dy[c] + dz[c] * dz[c]);
    const double inv_r = 1.0 / r;
    const double nx = dx[c] * inv_r, ny = dy[c] * inv_r, nz = dz[c] * inv_r;
    double ft_x, ft_y, ft_z, normal;
    law.evaluate_components(nx, ny, nz, std::max(radius_sum[c] - r, 0.0), dvx[c], dvy[c], dvz[c], sx[c], sy[c], sz[c],
                            effective_radius[c], effective_mass[c], dt, history[c], fx[c], fy[c], fz[c], ft_x, ft_y,
                            ft_z, normal);
    tx[c] = ny * ft_z - nz * ft_y; ty[c] = nz * ft_x - nx * ft_z; tz[c] = nx * ft_y - ny * ft_x;
  }
}

}  // namespace intrude
