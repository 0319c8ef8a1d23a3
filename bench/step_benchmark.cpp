// Force + integrate step on a settled bed: the paper's law (LAMMPS gran/hertz/history), a
// frictional floor, x and y periodic, the LAMMPS-settled 3 x 3 cm bed replicated in x and y.
//
// Each case warms up once (contact histories start empty, as after LAMMPS read_data) and its
// repetitions then keep stepping the same engine: the bed is settled, so later steps cost the
// same, and the warm-up is not paid again per repetition.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <memory>
#include <tuple>

#include "engine/engine.hpp"
#include "io/lammps_data.hpp"

namespace {

using namespace intrude;

// INTRUDE_BENCH_WARMUP overrides it: the bed breathes after losing its contact histories, so
// the contact count (and the cost) depends somewhat on how long it has run.
int warmup_steps() {
  const char* s = std::getenv("INTRUDE_BENCH_WARMUP");
  return s ? std::atoi(s) : 200;
}

HertzHistoryLaw paper_law() {
  HertzHistoryLaw law;
  law.kn = 1e9;
  law.kt = 2.0 / 7.0 * law.kn;
  law.gamma_n = 3e8;
  law.gamma_t = 0.5 * law.gamma_n;
  law.friction = 0.3;
  return law;
}

std::unique_ptr<Engine<HertzHistoryLaw>> make_engine(int nx, int ny, int threads) {
  static const LammpsBed base = read_lammps_data(INTRUDE_BENCH_DATA_DIR "/bed_base_mu02.data");
  LammpsBed bed = replicate(base, nx, ny);
  bed.domain.periodic = {true, true, false};
  Particles particles;
  for (const GrainInit& g : bed.grains) particles.add(g);
  std::vector<Body> bodies{Body::plane({0.0, 0.0, 0.0}, {0.0, 0.0, 1.0})};
  EngineSettings settings;
  settings.timestep_s = 1e-6;
  settings.gravity = {0.0, 0.0, -9.81};
  settings.skin_m = 4e-4;
  settings.threads = threads;
  auto engine = std::make_unique<Engine<HertzHistoryLaw>>(std::move(particles), bed.domain, std::move(bodies),
                                                          LawTable<HertzHistoryLaw>::uniform(paper_law(), 1),
                                                          settings);
  for (int s = 0, n = warmup_steps(); s < n; ++s) engine->step();
  return engine;
}

// Repetitions of one case run back to back, so one cached engine is enough.
Engine<HertzHistoryLaw>& warmed_engine(int nx, int ny, int threads) {
  static std::tuple<int, int, int> key{0, 0, 0};
  static std::unique_ptr<Engine<HertzHistoryLaw>> engine;
  if (!engine || key != std::tuple{nx, ny, threads}) {
    engine.reset();
    engine = make_engine(nx, ny, threads);
    key = {nx, ny, threads};
  }
  return *engine;
}

void BM_Step(benchmark::State& state) {
  const int nx = static_cast<int>(state.range(0)), ny = static_cast<int>(state.range(1));
  const int threads = static_cast<int>(state.range(2));
  Engine<HertzHistoryLaw>* engine = nullptr;
  try {
    engine = &warmed_engine(nx, ny, threads);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  const std::uint64_t rebuilds_before = engine->rebuild_count();
  for (auto _ : state) engine->step();

  const double n = static_cast<double>(engine->particles().size());
  std::size_t contacts = 0;
  engine->for_each_contact([&contacts](const auto&) { ++contacts; });
  state.counters["grains"] = n;
  state.counters["grain_steps_per_s"] =
      benchmark::Counter(n * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["contacts_per_grain"] = static_cast<double>(contacts) / n;
  state.counters["rebuilds"] = static_cast<double>(engine->rebuild_count() - rebuilds_before);
}

// Sizes: 2x2 (25,952), 4x4 (103,808, the LAMMPS reference) and 5x6 (194,640) copies of the bed.
// Iterations are fixed at about a second of stepping per repetition on one core.
void step_cases(benchmark::internal::Benchmark* b) {
  b->ArgNames({"nx", "ny", "threads"})->UseRealTime()->Unit(benchmark::kMillisecond);
}
BENCHMARK(BM_Step)->Apply(step_cases)->Args({2, 2, 1})->Args({2, 2, 2})->Iterations(300);
BENCHMARK(BM_Step)->Apply(step_cases)->Args({4, 4, 1})->Args({4, 4, 2})->Iterations(80);
BENCHMARK(BM_Step)->Apply(step_cases)->Args({5, 6, 1})->Args({5, 6, 2})->Iterations(40);

}  // namespace

BENCHMARK_MAIN();
