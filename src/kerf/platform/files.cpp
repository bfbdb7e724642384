#include "kerf/platform/files.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "kerf/platform/fault.hpp"

namespace kerf::platform {

std::string systemError(const std::string& what, const std::filesystem::path& path) {
  return what + " '" + path.string() + "': " + std::strerror(errno);
}

// write() until every byte is out (regular files rarely write short, but may on EINTR).
bool writeAll(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

void writeFileAtomic(const std::filesystem::path& path, std::string_view bytes) {
  const std::filesystem::path tmp = path.string() + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(systemError("cannot create", tmp));
  const bool ok = writeAll(fd, bytes.data(), bytes.size()) && ::fsync(fd) == 0;
  const int savedErrno = errno;
  ::close(fd);
  if (!ok) {
    errno = savedErrno;
    const std::string msg = systemError("cannot write", tmp);
    std::filesystem::remove(tmp);
    throw std::runtime_error(msg);
  }
  faultPoint(tmp);
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string msg = systemError("cannot rename '" + tmp.string() + "' to", path);
    std::filesystem::remove(tmp);
    throw std::runtime_error(msg);
  }
  // The rename is durable only once the directory entry is on disk.
  std::filesystem::path dir = path.parent_path();
  if (dir.empty()) dir = ".";
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
  faultPoint(path);
}

std::string readFile(const std::filesystem::path& path, std::size_t maxBytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(systemError("cannot open", path));
  std::string out;
  char buf[1 << 16];
  while (in) {
    in.read(buf, sizeof buf);
    const auto n = static_cast<std::size_t>(in.gcount());
    if (n > maxBytes - std::min(maxBytes, out.size()))
      throw FileTooLarge(fmt::format("'{}' holds more than {} bytes", path.string(), maxBytes));
    out.append(buf, n);
  }
  if (in.bad()) throw std::runtime_error(systemError("cannot read", path));
  return out;
}

}  // namespace kerf::platform
