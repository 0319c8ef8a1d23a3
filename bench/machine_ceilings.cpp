// This machine's two ceilings for the roofline of docs/performance.md: the memory bandwidth,
// as a STREAM-like triad a[i] = b[i] + s c[i] over arrays far larger than the caches (the triad
// moves 24 B per element, or 32 B where the store first reads the line: both are printed), and
// the peak double-precision rate, as independent chains of fused multiply-adds in the widest
// vectors the compiler targets. Each on 1 thread and on all of them, the best of `rounds`
// repetitions (STREAM's rule: the best is the one the machine's noise disturbed least).
//
//   intrude_machine_ceilings [rounds]      # prints CSV: ceiling,threads,value,unit
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// GB/s of a triad over n doubles per array (24 B per element counted).
double triad_gb_s(std::vector<double>& a, const std::vector<double>& b, const std::vector<double>& c, int threads, int rounds) {
  const long n = static_cast<long>(a.size());
  const double s = 3.0;
  double best = 1e30;
  for (int r = 0; r < rounds; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
#pragma omp parallel for num_threads(threads) schedule(static)
    for (long i = 0; i < n; ++i) a[i] = b[i] + s * c[i];
    best = std::min(best, seconds_since(t0));
  }
  return 24.0 * static_cast<double>(n) / best / 1e9;
}

// GFLOP/s of 16 independent chains of 8-wide fused multiply-adds per thread (2 flops each).
double fma_gflop_s(int threads, int rounds) {
  constexpr int kChains = 16, kWidth = 8;
  constexpr long kIterations = 20'000'000;
  double best = 1e30, sink = 0.0;
  for (int r = 0; r < rounds; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
#pragma omp parallel num_threads(threads) reduction(+ : sink)
    {
      double acc[kChains][kWidth];
      for (int c = 0; c < kChains; ++c)
        for (int w = 0; w < kWidth; ++w) acc[c][w] = 1.0 + 1e-9 * (c * kWidth + w + omp_get_thread_num());
      const double m = 0.999999999, add = 1e-9;
      for (long it = 0; it < kIterations; ++it) {
#pragma GCC unroll 16
        for (int c = 0; c < kChains; ++c) {
#pragma omp simd
          for (int w = 0; w < kWidth; ++w) acc[c][w] = __builtin_fma(acc[c][w], m, add);
        }
      }
      for (int c = 0; c < kChains; ++c)
        for (int w = 0; w < kWidth; ++w) sink += acc[c][w];
    }
    best = std::min(best, seconds_since(t0));
  }
  if (sink == 0.0) std::puts("#");  // keeps the chains alive
  return 2.0 * kChains * kWidth * static_cast<double>(kIterations) * threads / best / 1e9;
}

}  // namespace

int main(int argc, char** argv) {
  const int rounds = argc > 1 ? std::max(1, std::atoi(argv[1])) : 10;
  const int all = omp_get_max_threads();
  const long n = 1L << 25;  // 3 arrays of 256 MiB: far past any cache
  std::vector<double> a(n, 0.0), b(n, 1.0), c(n, 2.0);
  std::printf("ceiling,threads,value,unit\n");
  for (int threads : {1, all}) {
    const double gb = triad_gb_s(a, b, c, threads, rounds);
    std::printf("triad_bandwidth,%d,%.2f,GB/s\n", threads, gb);
    std::printf("triad_bandwidth_with_write_allocate,%d,%.2f,GB/s\n", threads, gb * 32.0 / 24.0);
    std::printf("peak_fma,%d,%.1f,GFLOP/s\n", threads, fma_gflop_s(threads, std::max(1, rounds / 3)));
    if (all == 1) break;
  }
  return a[n / 2] == 7.0 ? 0 : 1;  // 1 + 3 * 2
}
