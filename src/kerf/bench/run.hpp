#pragma once
// `kerf bench` on a resolved config: the scene prepared once, then timed on one team size
// or, for a thread curve, on every count from the same kept state; the report on stdout.
#include "kerf/bench/options.hpp"
#include "kerf/saw/config.hpp"

namespace kerf::bench {

/// Prepares `o.scene` of config `c` (its preset's contact model and grains; the sawing
/// scene's whole set-up), times it and prints the report (one JSON line with `o.json`, else
/// text). Returns platform::kOk, or platform::kFailed where the counts of `o.threadCurve`
/// ended in different states (said on stderr).
int run(const Options& o, const Config& c);

}  // namespace kerf::bench
