#include "engine/thread_exchange.hpp"

#include <cstring>
#include <exception>
#include <string>
#include <thread>

#include "core/error.hpp"

namespace intrude {

namespace {

const char* const kAborted = "a virtual rank failed, so the others stop";

Bytes bytes_of(std::span<const double> values) {
  Bytes b(values.size_bytes());
  if (!values.empty()) std::memcpy(b.data(), values.data(), values.size_bytes());
  return b;
}

}  // namespace

ThreadHub::ThreadHub(int ranks) : ranks_(ranks), slots_(static_cast<std::size_t>(ranks) * ranks) {
  if (ranks < 1) throw InputError("ranks", std::to_string(ranks), "at least 1");
}

void ThreadHub::abort() {
  std::lock_guard lock(mutex_);
  aborted_ = true;
  arrived_.notify_all();
}

void ThreadHub::arrive_and_wait() {
  std::unique_lock lock(mutex_);
  if (aborted_) throw RunError(kAborted);
  const std::uint64_t generation = generation_;
  if (++waiting_ == ranks_) {
    waiting_ = 0;
    ++generation_;
    arrived_.notify_all();
    return;
  }
  arrived_.wait(lock, [&] { return generation_ != generation || aborted_; });
  if (generation_ == generation) throw RunError(kAborted);
}

void ThreadExchange::max_in_place(std::span<double> values) {
  hub_.slot(rank_, 0) = bytes_of(values);
  hub_.arrive_and_wait();
  std::vector<double> rows(values.size() * static_cast<std::size_t>(size()));
  for (int r = 0; r < size(); ++r) {
    const Bytes& theirs = hub_.slot(r, 0);
    if (theirs.size() != values.size_bytes()) throw RunError("max_in_place: the ranks passed different counts");
    if (!theirs.empty()) std::memcpy(rows.data() + static_cast<std::size_t>(r) * values.size(), theirs.data(), theirs.size());
  }
  hub_.arrive_and_wait();
  fold_max_in_rank_order(rows, values);
}

std::vector<Bytes> ThreadExchange::all_to_all(std::vector<Bytes> outgoing) {
  if (static_cast<int>(outgoing.size()) != size()) throw RunError("all_to_all: one message per rank is needed");
  for (int to = 0; to < size(); ++to) hub_.slot(rank_, to) = std::move(outgoing[static_cast<std::size_t>(to)]);
  hub_.arrive_and_wait();
  std::vector<Bytes> incoming(static_cast<std::size_t>(size()));
  for (int from = 0; from < size(); ++from) incoming[static_cast<std::size_t>(from)] = std::move(hub_.slot(from, rank_));
  hub_.arrive_and_wait();
  return incoming;
}

std::vector<Bytes> ThreadExchange::gather(int root, Bytes mine) {
  hub_.slot(rank_, root) = std::move(mine);
  hub_.arrive_and_wait();
  std::vector<Bytes> all;
  if (rank_ == root) {
    all.resize(static_cast<std::size_t>(size()));
    for (int from = 0; from < size(); ++from) all[static_cast<std::size_t>(from)] = std::move(hub_.slot(from, root));
  }
  hub_.arrive_and_wait();
  return all;
}

void ThreadExchange::broadcast(int root, Bytes& bytes) {
  if (rank_ == root) hub_.slot(root, root) = bytes;
  hub_.arrive_and_wait();
  if (rank_ != root) bytes = hub_.slot(root, root);
  hub_.arrive_and_wait();
}

void run_virtual_ranks(int ranks, const std::function<void(Exchange&)>& body) {
  ThreadHub hub(ranks);
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(ranks));
  std::vector<bool> aborted(static_cast<std::size_t>(ranks), false);
  std::vector<std::thread> threads;
  threads.reserve(static_cast<std::size_t>(ranks));
  for (int r = 0; r < ranks; ++r) {
    threads.emplace_back([&, r] {
      ThreadExchange exchange(hub, r);
      try {
        body(exchange);
      } catch (const RunError& e) {
        errors[static_cast<std::size_t>(r)] = std::current_exception();
        aborted[static_cast<std::size_t>(r)] = std::string(e.what()) == kAborted;
        hub.abort();
      } catch (...) {
        errors[static_cast<std::size_t>(r)] = std::current_exception();
        hub.abort();
      }
    });
  }
  for (std::thread& t : threads) t.join();
  for (int r = 0; r < ranks; ++r) {
    if (errors[static_cast<std::size_t>(r)] && !aborted[static_cast<std::size_t>(r)]) std::rethrow_exception(errors[static_cast<std::size_t>(r)]);
  }
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace intrude
