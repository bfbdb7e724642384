#include "kerf/platform/output_dir.hpp"

#include <fmt/format.h>
#include <limits.h>
#include <sys/stat.h>
#include <sys/statfs.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstring>
#include <vector>

namespace kerf::platform {
namespace fs = std::filesystem;
namespace {

constexpr long kProcMagic = 0x9fa0;         // PROC_SUPER_MAGIC (linux/magic.h)
constexpr long kSysfsMagic = 0x62656572;    // SYSFS_MAGIC
constexpr long kCgroupMagic = 0x27e0eb;     // CGROUP_SUPER_MAGIC
constexpr long kCgroup2Magic = 0x63677270;  // CGROUP2_SUPER_MAGIC

std::string shortName(const std::string& s) {
  return s.size() <= 40 ? s : s.substr(0, 20) + "..." + s.substr(s.size() - 12);
}

/// Why nothing can be created in the existing directory `base`, or "".
std::string probe(const fs::path& base) {
  struct statvfs vfs {};
  if (::statvfs(base.c_str(), &vfs) == 0 && (vfs.f_flag & ST_RDONLY) != 0)
    return fmt::format("'{}' is on a read-only file system", base.string());
  struct statfs sfs {};
  if (::statfs(base.c_str(), &sfs) == 0) {
    const long type = static_cast<long>(sfs.f_type);
    if (type == kProcMagic || type == kSysfsMagic || type == kCgroupMagic || type == kCgroup2Magic)
      return fmt::format("'{}' is in a kernel file system (/proc, /sys), which holds no files",
                         base.string());
  }
  std::string name = (base / ".kerf-probe-XXXXXX").string();
  std::vector<char> buf(name.begin(), name.end());
  buf.push_back('\0');
  if (::mkdtemp(buf.data()) == nullptr) {
    const int err = errno;
    if (err == EACCES || err == EPERM)
      return fmt::format("no permission to create files in '{}'", base.string());
    return fmt::format("cannot create files in '{}': {}", base.string(), std::strerror(err));
  }
  ::rmdir(buf.data());
  return {};
}
}  // namespace

std::string outputDirectoryProblem(const fs::path& dir) {
  if (dir.empty()) return "the directory name is empty";
  std::error_code ec;
  const fs::path abs = fs::absolute(dir, ec).lexically_normal();
  if (ec) return fmt::format("cannot resolve the path: {}", ec.message());
  const std::size_t length = abs.native().size();
  if (length + kLongestRunFile >= PATH_MAX)
    return fmt::format(
        "the path is {} characters long; with the run's files in it (up to {} more) it exceeds "
        "the system's limit of {}",
        length, kLongestRunFile, PATH_MAX - 1);
  // The nearest existing ancestor, and the names to be created below it.
  fs::path base = abs;
  std::vector<std::string> missing;
  struct stat st {};
  while (::stat(base.c_str(), &st) != 0) {
    const int err = errno;
    if (err == EACCES) return fmt::format("no permission to enter '{}'", base.string());
    // ENAMETOOLONG: a name to be created is too long; said below, with its length.
    if (err != ENOENT && err != ENOTDIR && err != ENAMETOOLONG)
      return fmt::format("cannot look at '{}': {}", base.string(), std::strerror(err));
    // A dangling symbolic link: creating the directory there would fail with "File exists".
    std::error_code lec;
    if (err == ENOENT && fs::is_symlink(fs::symlink_status(base, lec)))
      return fmt::format("'{}' is a symbolic link to '{}', which does not exist", base.string(),
                         fs::read_symlink(base, lec).string());
    if (!base.has_relative_path()) return fmt::format("'{}' does not exist", base.string());
    missing.push_back(base.filename().string());
    base = base.parent_path();
  }
  if (!S_ISDIR(st.st_mode))
    return base == abs ? "it exists and is not a directory (a file?)"
                       : fmt::format("'{}' is not a directory (a file?)", base.string());
  long nameMax = ::pathconf(base.c_str(), _PC_NAME_MAX);
  if (nameMax <= 0) nameMax = NAME_MAX;
  for (const std::string& name : missing)
    if (name.size() > static_cast<std::size_t>(nameMax))
      return fmt::format("the name '{}' has {} characters; the file system allows {}",
                         shortName(name), name.size(), nameMax);
  return probe(base);
}

int removeStaleTempFiles(const fs::path& dir) {
  int removed = 0;
  for (const fs::path& d : {dir, dir / "vtk", dir / "figures"}) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(d, ec)) {
      const std::string name = e.path().filename().string();
      const auto at = name.rfind(".tmp.");
      if (at == std::string::npos || at == 0 || at + 5 == name.size()) continue;
      bool digits = true;
      for (std::size_t i = at + 5; i < name.size(); ++i)
        digits = digits && std::isdigit(static_cast<unsigned char>(name[i])) != 0;
      std::error_code rm;
      if (digits && e.is_regular_file(rm) && fs::remove(e.path(), rm)) ++removed;
    }
  }
  return removed;
}

}  // namespace kerf::platform
