#pragma once
// Whole files: kerf's one way of reading a file and of replacing one atomically, and the
// low-level helpers the CSV writer shares with them.
#include <cstddef>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace kerf::platform {

/// Replaces `path` by `bytes` so that a crash at any moment leaves either the old file
/// or the new one, never a mix: writes `path.tmp.<pid>`, fsyncs it, renames it over
/// `path` and fsyncs the directory. Throws std::runtime_error (naming the path and the
/// system error) on failure, after removing the temporary file.
void writeFileAtomic(const std::filesystem::path& path, std::string_view bytes);
/// A file holds more than readFile() was allowed to read.
struct FileTooLarge : std::runtime_error {
  using std::runtime_error::runtime_error;
};
/// The whole file as bytes; throws std::runtime_error naming the path, FileTooLarge when it
/// holds more than `maxBytes` (reading stops there: /dev/zero is no endless config).
std::string readFile(const std::filesystem::path& path,
                     std::size_t maxBytes = static_cast<std::size_t>(-1));

/// write() until every byte is out (through EINTR); false on an error (errno says which).
bool writeAll(int fd, const char* data, std::size_t size);
/// "WHAT 'PATH': <strerror(errno)>", the text of a failed system call on a file.
std::string systemError(const std::string& what, const std::filesystem::path& path);

}  // namespace kerf::platform
