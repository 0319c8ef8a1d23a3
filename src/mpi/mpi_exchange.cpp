#include "mpi/mpi_exchange.hpp"

#include <limits>
#include <string>

#include "core/error.hpp"

namespace intrude {

namespace {

int count_of(std::size_t bytes) {
  if (bytes > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    throw RunError("a message of " + std::to_string(bytes) + " bytes is more than MPI's int counts carry");
  }
  return static_cast<int>(bytes);
}

std::vector<int> displacements(const std::vector<int>& counts) {
  std::vector<int> d(counts.size(), 0);
  long long at = 0;
  for (std::size_t k = 0; k < counts.size(); ++k) {
    d[k] = count_of(static_cast<std::size_t>(at));
    at += counts[k];
  }
  count_of(static_cast<std::size_t>(at));
  return d;
}

}  // namespace

MpiExchange::MpiExchange(MPI_Comm comm) : comm_(comm) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
}

void MpiExchange::max_in_place(std::span<double> values) {
  const int n = count_of(values.size());
  std::vector<double> all(static_cast<std::size_t>(n) * static_cast<std::size_t>(size_));
  MPI_Allgather(values.data(), n, MPI_DOUBLE, all.data(), n, MPI_DOUBLE, comm_);
  fold_max_in_rank_order(all, values);
}

std::vector<Bytes> MpiExchange::all_to_all(std::vector<Bytes> outgoing) {
  if (static_cast<int>(outgoing.size()) != size_) throw RunError("all_to_all: one message per rank is needed");
  std::vector<int> send_counts(static_cast<std::size_t>(size_)), receive_counts(static_cast<std::size_t>(size_));
  Bytes send;
  for (int r = 0; r < size_; ++r) {
    send_counts[static_cast<std::size_t>(r)] = count_of(outgoing[static_cast<std::size_t>(r)].size());
    send.insert(send.end(), outgoing[static_cast<std::size_t>(r)].begin(), outgoing[static_cast<std::size_t>(r)].end());
  }
  MPI_Alltoall(send_counts.data(), 1, MPI_INT, receive_counts.data(), 1, MPI_INT, comm_);
  const std::vector<int> send_at = displacements(send_counts), receive_at = displacements(receive_counts);
  Bytes receive(static_cast<std::size_t>(receive_at.back()) + static_cast<std::size_t>(receive_counts.back()));
  MPI_Alltoallv(send.data(), send_counts.data(), send_at.data(), MPI_BYTE, receive.data(), receive_counts.data(), receive_at.data(),
                MPI_BYTE, comm_);
  std::vector<Bytes> incoming(static_cast<std::size_t>(size_));
  for (int r = 0; r < size_; ++r) {
    const auto at = receive.begin() + receive_at[static_cast<std::size_t>(r)];
    incoming[static_cast<std::size_t>(r)].assign(at, at + receive_counts[static_cast<std::size_t>(r)]);
  }
  return incoming;
}

std::vector<Bytes> MpiExchange::gather(int root, Bytes mine) {
  const int n = count_of(mine.size());
  std::vector<int> counts(static_cast<std::size_t>(size_));
  MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, root, comm_);
  std::vector<int> at;
  Bytes all;
  if (rank_ == root) {
    at = displacements(counts);
    all.resize(static_cast<std::size_t>(at.back()) + static_cast<std::size_t>(counts.back()));
  }
  MPI_Gatherv(mine.data(), n, MPI_BYTE, all.data(), counts.data(), rank_ == root ? at.data() : nullptr, MPI_BYTE, root, comm_);
  std::vector<Bytes> out;
  if (rank_ != root) return out;
  out.resize(static_cast<std::size_t>(size_));
  for (int r = 0; r < size_; ++r) {
    const auto from = all.begin() + at[static_cast<std::size_t>(r)];
    out[static_cast<std::size_t>(r)].assign(from, from + counts[static_cast<std::size_t>(r)]);
  }
  return out;
}

void MpiExchange::broadcast(int root, Bytes& bytes) {
  unsigned long long n = bytes.size();
  MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG_LONG, root, comm_);
  bytes.resize(static_cast<std::size_t>(n));
  MPI_Bcast(bytes.data(), count_of(static_cast<std::size_t>(n)), MPI_BYTE, root, comm_);
}

}  // namespace intrude
