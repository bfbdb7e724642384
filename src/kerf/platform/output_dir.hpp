#pragma once
// Checking an output directory (`--out`) before anything is written:
// a file where the directory should be, /proc, a read-only file system, no permission or
// a name too long must be refused up front, not end a run with a raw filesystem error
// or leave partial files behind.
#include <filesystem>
#include <string>

namespace kerf::platform {

/// The longest path, relative to a run directory, that a run writes (a figure's or a VTK
/// file's temporary name); a directory whose path leaves less room is refused.
inline constexpr std::size_t kLongestRunFile = 64;

/// Why `dir` cannot be created (if missing) and written into as an output directory, or ""
/// when it can. Creates nothing that stays: where the directory exists or its nearest
/// existing ancestor is a directory, a probe directory is made there and removed again,
/// which is the only reliable test of permissions, quotas and read-only mounts.
std::string outputDirectoryProblem(const std::filesystem::path& dir);

/// Removes what an atomic write killed between its write and its rename leaves in a run
/// directory (`NAME.tmp.PID`, table.hpp's writeFileAtomic) from `dir`, `dir`/vtk and
/// `dir`/figures; call it only while holding the directory's lock. Returns how many.
int removeStaleTempFiles(const std::filesystem::path& dir);

}  // namespace kerf::platform
