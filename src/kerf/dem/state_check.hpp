#pragma once
// Checks of a state read back from a checkpoint (World::checkState, the sawing process's
// checkRestored): a checksum guards against damage, not against a file that no run wrote.
// Each failure throws std::runtime_error naming the field, the value and what is allowed.
#include <string>

#include "kerf/geom/vec.hpp"

namespace kerf::dem::check {

/// `v` with all its digits (%.17g).
std::string number(double v);
[[noreturn]] void fail(const std::string& what);
/// lo <= v <= hi (NaN fails too).
void range(const std::string& field, double v, double lo, double hi);
void finite(const std::string& field, double v);
void finite(const std::string& field, const Vec3& v);

}  // namespace kerf::dem::check
