#include "kerf/study/ranks.hpp"

#include <fmt/format.h>

#include <cstdlib>

#include "kerf/config/config_toml.hpp"

#ifdef KERF_HAVE_MPI
#include <mpi.h>
#endif

namespace kerf::study {

namespace {

int envInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  char* end = nullptr;
  const long x = std::strtol(v, &end, 10);
  return (end && *end == '\0') ? static_cast<int>(x) : fallback;
}

}  // namespace

bool builtWithMpi() {
#ifdef KERF_HAVE_MPI
  return true;
#else
  return false;
#endif
}

Ranks detectRanks(int* argc, char*** argv) {
  Ranks r;
  const int envSize = envInt("OMPI_COMM_WORLD_SIZE", envInt("PMI_SIZE", envInt("PMIX_SIZE", 1)));
  if (envSize <= 1) return r;
  r.localSize = envInt("OMPI_COMM_WORLD_LOCAL_SIZE", envInt("MPI_LOCALNRANKS", 1));
#ifdef KERF_HAVE_MPI
  MPI_Init(argc, argv);
  MPI_Comm_rank(MPI_COMM_WORLD, &r.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &r.size);
  r.mpi = true;
#else
  (void)argc;
  (void)argv;
  throw config::ConfigError(fmt::format(
      "started as one of {} ranks, but this kerf was built without MPI (cmake "
      "-DKERF_WITH_MPI=ON with an MPI installed, as scripts/setup.sh does); without MPI, "
      "run one case per task with `kerf sweep STUDY --out DIR --case K` (a batch array)",
      envSize));
#endif
  return r;
}

void finalize(const Ranks& r) {
#ifdef KERF_HAVE_MPI
  if (r.mpi) MPI_Finalize();
#else
  (void)r;
#endif
}

void barrier(const Ranks& r) {
#ifdef KERF_HAVE_MPI
  if (r.mpi && r.size > 1) MPI_Barrier(MPI_COMM_WORLD);
#else
  (void)r;
#endif
}

}  // namespace kerf::study
