#pragma once
// The OpenMP team size, process-wide: the commands' choice (`kerf run --threads`,
// `--max-threads` and the free cores of platform::CoreShare; `kerf bench --threads` and
// `--thread-curve`; the Python module's runs). The core sets nothing global.

namespace kerf::platform {

/// The OpenMP team a parallel region will get now (1 in a build without OpenMP).
int teamSize();
/// Sets it to `threads` (0 keeps it) and returns teamSize().
int setTeamSize(int threads);

}  // namespace kerf::platform
