#pragma once
// The ranks of a sweep under mpirun: which cases this process runs, and the barrier before
// rank 0 aggregates. MPI says which rank this is and MPI_Barrier waits. A kerf built
// without MPI refuses to start under a launcher that starts several ranks (each would run
// every case): `kerf sweep --case K` serves batch arrays without MPI.
#include <string>

namespace kerf::study {

struct Ranks {
  int rank = 0, size = 1, localSize = 1;
  bool mpi = false;  // MPI_Init was called
};

/// Whether this kerf was built with MPI (KERF_WITH_MPI and an MPI found at configure time).
bool builtWithMpi();

/// This process's rank. Under mpirun (OpenMPI's OMPI_COMM_WORLD_*, or a PMI launcher's
/// PMI_*) with MPI compiled in, MPI_Init is called (finalize() ends it). Without MPI
/// compiled in, a launcher's environment of more than one rank throws config::ConfigError
/// naming the way without MPI (`--case`).
Ranks detectRanks(int* argc, char*** argv);
/// MPI_Finalize where detectRanks called MPI_Init.
void finalize(const Ranks& r);

/// Waits until every rank has run its cases (MPI_Barrier; nothing for one rank).
void barrier(const Ranks& r);

}  // namespace kerf::study
