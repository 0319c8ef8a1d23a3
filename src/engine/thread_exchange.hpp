#pragma once
// N ranks as N threads of one process (docs/mpi-design.md, stage 1): the decomposed engine's
// tests run every rank count in one test binary, without MPI. The ranks share a hub of
// mailboxes; each collective writes its slots, meets the others at a barrier, reads, and meets
// them again before the slots are reused. A rank that throws aborts the hub, so that the
// others, waiting at a barrier, throw too instead of hanging; run_virtual_ranks rethrows the
// first rank's error.
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <vector>

#include "engine/exchange.hpp"

namespace intrude {

class ThreadHub {
 public:
  explicit ThreadHub(int ranks);
  int size() const { return ranks_; }
  // Every rank waiting at the barrier, or arriving later, throws RunError.
  void abort();
  // Blocks until all ranks have arrived (or the hub is aborted: throws RunError).
  void arrive_and_wait();
  // The slot a message from `from` to `to` passes through.
  Bytes& slot(int from, int to) { return slots_[static_cast<std::size_t>(from) * ranks_ + to]; }

 private:
  int ranks_;
  std::vector<Bytes> slots_;
  std::mutex mutex_;
  std::condition_variable arrived_;
  int waiting_ = 0;
  std::uint64_t generation_ = 0;
  bool aborted_ = false;
};

class ThreadExchange final : public Exchange {
 public:
  ThreadExchange(ThreadHub& hub, int rank) : hub_(hub), rank_(rank) {}
  int rank() const override { return rank_; }
  int size() const override { return hub_.size(); }
  void max_in_place(std::span<double> values) override;
  std::vector<Bytes> all_to_all(std::vector<Bytes> outgoing) override;
  std::vector<Bytes> gather(int root, Bytes mine) override;
  void broadcast(int root, Bytes& bytes) override;

 private:
  ThreadHub& hub_;
  int rank_;
};

// Runs body(exchange) on `ranks` threads, one rank each, and waits for all of them. If any
// rank throws, the others are released from their collectives and the lowest rank's original
// error (not the others' "aborted") is rethrown here.
void run_virtual_ranks(int ranks, const std::function<void(Exchange&)>& body);

}  // namespace intrude
