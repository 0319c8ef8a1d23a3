#pragma once
// The Exchange over OpenMPI (issue 30, docs/mpi-design.md stage 3): bytes through
// MPI_Alltoallv, MPI_Gatherv and MPI_Bcast, and the maximum as an all-gather folded by
// fold_max_in_rank_order on every rank (MPI_MAX leaves +0 against -0 and NaNs to the library). Built only with -DINTRUDE_MPI=ON; the caller owns MPI_Init.
#include <mpi.h>

#include "engine/exchange.hpp"

namespace intrude {

class MpiExchange final : public Exchange {
 public:
  explicit MpiExchange(MPI_Comm comm = MPI_COMM_WORLD);
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void max_in_place(std::span<double> values) override;
  std::vector<Bytes> all_to_all(std::vector<Bytes> outgoing) override;
  std::vector<Bytes> gather(int root, Bytes mine) override;
  void broadcast(int root, Bytes& bytes) override;

 private:
  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
};

}  // namespace intrude
