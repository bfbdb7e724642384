#include "kerf/platform/team_size.hpp"

#include <algorithm>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace kerf::platform {

int teamSize() {
#ifdef _OPENMP
  return std::max(1, omp_get_max_threads());
#else
  return 1;
#endif
}

int setTeamSize([[maybe_unused]] int threads) {
#ifdef _OPENMP
  if (threads > 0) omp_set_num_threads(threads);
#endif
  return teamSize();
}

}  // namespace kerf::platform
