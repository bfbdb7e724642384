// The OpenMP team size the commands set (src/kerf/platform/team_size.hpp): what is set is what
// the next parallel region gets, and 0 keeps it.
#include <gtest/gtest.h>

#include "kerf/platform/team_size.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace {

int threadsOfARegion() {
  int n = 1;
#ifdef _OPENMP
#pragma omp parallel
  {
#pragma omp single
    n = omp_get_num_threads();
  }
#endif
  return n;
}

}  // namespace

TEST(TeamSize, ASetCountIsWhatTheNextRegionGetsAndZeroKeepsIt) {
  const int before = kerf::platform::teamSize();
#ifdef _OPENMP
  // More threads than this machine may have cores: without dynamic adjustment (OMP_DYNAMIC
  // could turn it on) OpenMP gives what is asked, so the count does not depend on the machine.
  omp_set_dynamic(0);
  EXPECT_EQ(kerf::platform::setTeamSize(3), 3);
  EXPECT_EQ(kerf::platform::teamSize(), 3);
  EXPECT_EQ(threadsOfARegion(), 3);
  EXPECT_EQ(kerf::platform::setTeamSize(0), 3);
  EXPECT_EQ(kerf::platform::setTeamSize(1), 1);
  EXPECT_EQ(threadsOfARegion(), 1);
#else
  EXPECT_EQ(kerf::platform::setTeamSize(3), 1);  // a build without OpenMP runs on one thread
#endif
  kerf::platform::setTeamSize(before);
}
