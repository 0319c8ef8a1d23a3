// The decomposed engine over real MPI ranks (issue 30): run as
//     mpirun -np N intrude_mpi_tests THREADS NX LAYERS
// every rank runs the one-rank, one-thread reference itself (the same bits on each), then its
// share of the decomposed run, and compares its own grains and, every 100 steps, the free
// ball and the body loads with the reference, to the bit. Exit 0 only if nothing differs on
// any rank, every grain is owned by exactly one rank, and with several ranks some rank held
// ghosts.
#include <mpi.h>

#include <cstdio>
#include <cstdlib>
#include <exception>

#include "mpi/mpi_exchange.hpp"
#include "stirred_packing.hpp"

using namespace intrude;
using namespace intrude::stirred_packing;

int main(int argc, char** argv) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  const int threads = argc > 1 ? std::atoi(argv[1]) : 1;
  const int nx = argc > 2 ? std::atoi(argv[2]) : 10;
  const int layers = argc > 3 ? std::atoi(argv[3]) : 6;
  constexpr int kChunk = 100;
  long long counts[4] = {0, 0, 0, 0};  // differing grains, differing chunks, own grains, ghosts
  int rank = 0, ranks = 1;
  std::size_t total_grains = 0;
  try {
    MpiExchange exchange;
    rank = exchange.rank();
    ranks = exchange.size();
    Engine<HertzHistoryLaw> reference = colliding_grains(1, nx, layers);
    reference.compute_forces();
    std::vector<std::vector<double>> expected_bodies;
    for (int s = 0; s < kSteps; s += kChunk) {
      reference.run(kChunk);
      expected_bodies.push_back(bodies_state(reference));
    }
    const std::map<GrainId, GrainState> expected = own_grains(reference);
    total_grains = expected.size();
    Engine<HertzHistoryLaw> engine = colliding_grains(threads, nx, layers);
    engine.decompose(exchange);
    engine.compute_forces();
    for (int s = 0, chunk = 0; s < kSteps; s += kChunk, ++chunk) {
      engine.run(kChunk);
      counts[1] += bodies_state(engine) != expected_bodies[static_cast<std::size_t>(chunk)] ? 1 : 0;
    }
    const std::map<GrainId, GrainState> mine = own_grains(engine);
    for (const auto& [id, state] : mine) counts[0] += same_bits(state, expected.at(id)) ? 0 : 1;
    counts[2] = static_cast<long long>(mine.size());
    counts[3] = static_cast<long long>(engine.particles().size() - mine.size());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rank %d: %s\n", rank, e.what());
    MPI_Abort(MPI_COMM_WORLD, 2);
  }
  long long sums[4];
  MPI_Allreduce(counts, sums, 4, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
  const bool ok = sums[0] == 0 && sums[1] == 0 && sums[2] == static_cast<long long>(total_grains) && (ranks == 1) == (sums[3] == 0);
  if (rank == 0) {
    std::printf("%d ranks x %d threads: %lld own grains of %zu, %lld differ from the one-rank run; %lld chunks with the ball or a "
                "body load differing; %lld ghosts: %s\n",
                ranks, threads, sums[2], total_grains, sums[0], sums[1], sums[3], ok ? "the same bits" : "FAILED");
  }
  MPI_Finalize();
  return ok ? 0 : 1;
}
