#pragma once
// The ranks of a sweep under mpirun (or another launcher): which cases this process runs,
// and the barrier before rank 0 aggregates. With MPI compiled in, MPI says which rank this
// is and MPI_Barrier waits; without it, the launcher's environment says, and the ranks
// meet through marker files in the sweep directory, with a heartbeat so that a rank that
// died is reported instead of waited for forever.
#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace kerf::study {

struct Ranks {
  int rank = 0, size = 1, localSize = 1;
  bool mpi = false;  // MPI_Init was called
};

/// This process's rank. Under mpirun (OpenMPI's OMPI_COMM_WORLD_*, or a PMI launcher's
/// PMI_*) with MPI compiled in, MPI_Init is called (finalize() ends it).
Ranks detectRanks(int* argc, char*** argv);
/// MPI_Finalize where detectRanks called MPI_Init.
void finalize(const Ranks& r);

/// How long rank 0 waits for a sign of life (a heartbeat or its done marker) from a rank
/// that has not finished: $KERF_SWEEP_RANK_TIMEOUT_S, default 600 s.
std::chrono::milliseconds rankTimeout();

/// Without MPI, each rank but 0 rewrites DIR/.rank<k>.alive every `interval` while this
/// object lives, so rank 0 can tell a rank that is still running its cases from one that
/// died. Does nothing for one rank or under MPI.
class Heartbeat {
 public:
  Heartbeat(const Ranks& r, const std::filesystem::path& dir,
            std::chrono::milliseconds interval = std::chrono::seconds(10));
  ~Heartbeat();
  Heartbeat(const Heartbeat&) = delete;
  Heartbeat& operator=(const Heartbeat&) = delete;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Waits until every rank has run its cases. Under MPI: MPI_Barrier. Without MPI: every
/// rank writes DIR/.rank<k>.done; rank 0 waits for the others' markers (the other ranks
/// return at once, only rank 0 aggregates). A rank whose heartbeat and done marker stay
/// unchanged for `timeout` is given up. Returns the ranks given up (empty: all done).
std::vector<int> barrier(const Ranks& r, const std::filesystem::path& dir,
                         std::chrono::milliseconds timeout);

/// The message rank 0 prints for the ranks barrier() gave up.
std::string deadRanksMessage(const std::vector<int>& dead, const Ranks& r,
                             const std::filesystem::path& dir, std::chrono::milliseconds timeout);

}  // namespace kerf::study
