#pragma once
// The one interface through which ranks talk (issue 30, docs/mpi-design.md; DESIGN.md "MPI"):
// bytes and exact maxima only, so that no result depends on how a transport orders its sums.
// Every rank calls every collective, in the same order. SoloExchange is one rank and no
// transport: the build without MPI uses it and needs nothing else. ThreadExchange
// (engine/thread_exchange.hpp) runs N ranks as threads of one process, for the tests; an
// MpiExchange over OpenMPI is the third implementation (stage 3 of the design).
#include <cstddef>
#include <span>
#include <vector>

namespace intrude {

using Bytes = std::vector<std::byte>;

class Exchange {
 public:
  virtual ~Exchange() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // Each value replaced by its maximum over the ranks: exact, whatever the order.
  virtual void max_in_place(std::span<double> values) = 0;
  // outgoing[r] goes to rank r (outgoing has size() entries, one for this rank too); returns
  // what each rank sent to this one, indexed by the sender.
  virtual std::vector<Bytes> all_to_all(std::vector<Bytes> outgoing) = 0;
  // Every rank's bytes at `root`, indexed by rank; the other ranks get an empty list.
  virtual std::vector<Bytes> gather(int root, Bytes mine) = 0;
  // root's bytes on every rank (the others' `bytes` are replaced).
  virtual void broadcast(int root, Bytes& bytes) = 0;

  bool is_root() const { return rank() == 0; }
  // A collective with nothing in it: no rank leaves before every rank has come (so what one
  // rank wrote to disk before it, every rank can read after it).
  void wait_for_all() {
    double nothing = 0.0;
    max_in_place(std::span<double>(&nothing, 1));
  }
};

// max_in_place's rule, for every implementation: rows holds every rank's values, rank by
// rank, and each rank folds them in rank order from rank 0's, so that every rank gets the same
// bits even where the order would matter (+0 against -0, one NaN against another); a NaN
// anywhere wins, as an instability must reach every rank.
inline void fold_max_in_rank_order(std::span<const double> rows, std::span<double> values) {
  const std::size_t n = values.size();
  for (std::size_t r = 0; n > 0 && r * n < rows.size(); ++r) {
    for (std::size_t k = 0; k < n; ++k) {
      const double v = rows[r * n + k];
      if (r == 0 || v != v || v > values[k]) values[k] = v;
    }
  }
}

class SoloExchange final : public Exchange {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void max_in_place(std::span<double>) override {}
  std::vector<Bytes> all_to_all(std::vector<Bytes> outgoing) override { return outgoing; }
  std::vector<Bytes> gather(int, Bytes mine) override {
    std::vector<Bytes> all;
    all.push_back(std::move(mine));
    return all;
  }
  void broadcast(int, Bytes&) override {}
};

}  // namespace intrude
