#include "kerf/output/checkpoint.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <fstream>
#include <iterator>

#include "kerf/output/table.hpp"

namespace kerf::output {

namespace detail {
const char* typeName(TypeCode code) {
  switch (code) {
    case TypeCode::Blob:
      return "struct";
    case TypeCode::Bool:
      return "bool";
    case TypeCode::I8:
      return "i8";
    case TypeCode::U8:
      return "u8";
    case TypeCode::I16:
      return "i16";
    case TypeCode::U16:
      return "u16";
    case TypeCode::I32:
      return "i32";
    case TypeCode::U32:
      return "u32";
    case TypeCode::I64:
      return "i64";
    case TypeCode::U64:
      return "u64";
    case TypeCode::F32:
      return "f32";
    case TypeCode::F64:
      return "f64";
    case TypeCode::Char:
      return "char";
    case TypeCode::Vec3:
      return "Vec3";
    case TypeCode::Quat:
      return "Quat";
  }
  return "unknown type";
}
}  // namespace detail

namespace {

using detail::ItemKind;
using detail::TypeCode;

const char* kindName(ItemKind kind) {
  switch (kind) {
    case ItemKind::Scalar:
      return "value";
    case ItemKind::Vector:
      return "vector";
    case ItemKind::String:
      return "string";
    case ItemKind::Tag:
      return "tag";
  }
  return "unknown item";
}

std::string describe(std::uint8_t kind, std::uint8_t code, std::uint32_t size) {
  const auto k = static_cast<ItemKind>(kind);
  if (kind < 1 || kind > 4) return "an unknown item kind " + std::to_string(kind);
  std::string s = std::string("a ") + kindName(k);
  if (k == ItemKind::Scalar || k == ItemKind::Vector) {
    s += std::string(" of ") + detail::typeName(static_cast<TypeCode>(code)) + " (" +
         std::to_string(size) + " bytes)";
  }
  return s;
}

template <class T>
void storeLE(std::byte* at, T v) {
  std::memcpy(at, &v, sizeof v);  // little-endian host (static_assert in the header)
}
template <class T>
T loadLE(const std::byte* at) {
  T v;
  std::memcpy(&v, at, sizeof v);
  return v;
}

std::string hex32(std::uint32_t v) {
  char buf[11];
  std::snprintf(buf, sizeof buf, "0x%08x", v);
  return buf;
}

}  // namespace

std::uint32_t crc32(const void* data, std::size_t size) {
  // zlib's CRC-32 (the polynomial 0xEDB88320 kerf's own table used: the same bytes).
  return static_cast<std::uint32_t>(
      ::crc32_z(::crc32_z(0L, Z_NULL, 0), static_cast<const Bytef*>(data), size));
}

// ---------------------------------------------------------------------------------------
// ArchiveWriter

void ArchiveWriter::header(ItemKind kind, TypeCode code, std::size_t elementSize) {
  const std::uint8_t kc[2] = {static_cast<std::uint8_t>(kind), static_cast<std::uint8_t>(code)};
  raw(kc, 2);
  const auto size = static_cast<std::uint32_t>(elementSize);
  raw(&size, sizeof size);
}

void ArchiveWriter::raw(const void* data, std::size_t size) {
  if (size == 0) return;
  const auto* p = static_cast<const std::byte*>(data);
  bytes_.insert(bytes_.end(), p, p + size);
}

void ArchiveWriter::put(const std::vector<bool>& values) {
  header(ItemKind::Vector, TypeCode::Bool, 1);
  count(values.size());
  for (bool b : values) {
    const std::uint8_t v = b ? 1 : 0;
    raw(&v, 1);
  }
}

void ArchiveWriter::put(std::string_view text) {
  header(ItemKind::String, TypeCode::Char, 1);
  count(text.size());
  raw(text.data(), text.size());
}

void ArchiveWriter::put(const Vec3& v) {
  header(ItemKind::Scalar, TypeCode::Vec3, 3 * sizeof(double));
  raw(v.data(), 3 * sizeof(double));
}

void ArchiveWriter::put(const Quat& q) {
  header(ItemKind::Scalar, TypeCode::Quat, 4 * sizeof(double));
  raw(q.coeffs().data(), 4 * sizeof(double));  // x, y, z, w as Eigen stores them
}

void ArchiveWriter::put(const std::vector<Vec3>& values) {
  header(ItemKind::Vector, TypeCode::Vec3, 3 * sizeof(double));
  count(values.size());
  for (const Vec3& v : values) raw(v.data(), 3 * sizeof(double));
}

void ArchiveWriter::put(const std::vector<Quat>& values) {
  header(ItemKind::Vector, TypeCode::Quat, 4 * sizeof(double));
  count(values.size());
  for (const Quat& q : values) raw(q.coeffs().data(), 4 * sizeof(double));
}

void ArchiveWriter::putTag(std::string_view name) {
  header(ItemKind::Tag, TypeCode::Char, 1);
  count(name.size());
  raw(name.data(), name.size());
}

// ---------------------------------------------------------------------------------------
// ArchiveReader

ArchiveReader::ArchiveReader(std::vector<std::byte> payload, std::string source)
    : payload_(std::move(payload)), source_(std::move(source)) {}

void ArchiveReader::fail(const std::string& what) const {
  throw CheckpointError(source_ + ": item " + std::to_string(items_) + " at payload byte " +
                        std::to_string(itemStart_) + ": " + what);
}

void ArchiveReader::raw(void* out, std::size_t size) {
  if (size > remaining()) {
    fail("needs " + std::to_string(size) + " more bytes, only " + std::to_string(remaining()) +
         " left (truncated payload)");
  }
  if (size) std::memcpy(out, payload_.data() + pos_, size);
  pos_ += size;
}

void ArchiveReader::expectHeader(ItemKind kind, TypeCode code, std::size_t elementSize) {
  ++items_;
  itemStart_ = pos_;
  if (remaining() < 6) {
    fail("expected " +
         describe(static_cast<std::uint8_t>(kind), static_cast<std::uint8_t>(code),
                  static_cast<std::uint32_t>(elementSize)) +
         ", but the payload ends (" + std::to_string(remaining()) + " bytes left)");
  }
  std::uint8_t kc[2];
  std::uint32_t size = 0;
  raw(kc, 2);
  raw(&size, sizeof size);
  if (kc[0] != static_cast<std::uint8_t>(kind) || kc[1] != static_cast<std::uint8_t>(code) ||
      size != elementSize) {
    fail("expected " +
         describe(static_cast<std::uint8_t>(kind), static_cast<std::uint8_t>(code),
                  static_cast<std::uint32_t>(elementSize)) +
         ", found " + describe(kc[0], kc[1], size) + " (type mismatch)");
  }
}

std::uint64_t ArchiveReader::count(std::size_t elementSize) {
  std::uint64_t n = 0;
  raw(&n, sizeof n);
  // Check against what is left before resizing: a corrupt count must not allocate TBs.
  if (elementSize > 0 && n > remaining() / elementSize) {
    fail("claims " + std::to_string(n) + " elements of " + std::to_string(elementSize) +
         " bytes, only " + std::to_string(remaining()) + " bytes left (truncated payload)");
  }
  return n;
}

void ArchiveReader::get(std::vector<bool>& out) {
  expectHeader(ItemKind::Vector, TypeCode::Bool, 1);
  const std::uint64_t n = count(1);
  out.assign(n, false);
  for (std::uint64_t i = 0; i < n; ++i) {
    std::uint8_t v = 0;
    raw(&v, 1);
    out[i] = v != 0;
  }
}

void ArchiveReader::get(std::string& out) {
  expectHeader(ItemKind::String, TypeCode::Char, 1);
  out.resize(count(1));
  raw(out.data(), out.size());
}

void ArchiveReader::get(Vec3& out) {
  expectHeader(ItemKind::Scalar, TypeCode::Vec3, 3 * sizeof(double));
  raw(out.data(), 3 * sizeof(double));
}

void ArchiveReader::get(Quat& out) {
  expectHeader(ItemKind::Scalar, TypeCode::Quat, 4 * sizeof(double));
  raw(out.coeffs().data(), 4 * sizeof(double));
}

void ArchiveReader::get(std::vector<Vec3>& out) {
  expectHeader(ItemKind::Vector, TypeCode::Vec3, 3 * sizeof(double));
  out.resize(count(3 * sizeof(double)));
  for (Vec3& v : out) raw(v.data(), 3 * sizeof(double));
}

void ArchiveReader::get(std::vector<Quat>& out) {
  expectHeader(ItemKind::Vector, TypeCode::Quat, 4 * sizeof(double));
  out.resize(count(4 * sizeof(double)));
  for (Quat& q : out) raw(q.coeffs().data(), 4 * sizeof(double));
}

void ArchiveReader::expectTag(std::string_view name) {
  const std::size_t start = pos_;
  ++items_;
  itemStart_ = start;
  std::string found;
  bool isTag = false;
  if (remaining() >= 6) {
    std::uint8_t kc[2];
    std::uint32_t size = 0;
    raw(kc, 2);
    raw(&size, sizeof size);
    isTag = kc[0] == static_cast<std::uint8_t>(ItemKind::Tag);
    if (isTag) {
      found.resize(count(1));
      raw(found.data(), found.size());
    } else {
      found = describe(kc[0], kc[1], size);
    }
  } else {
    found = "the end of the payload";
  }
  if (!isTag || found != name) {
    fail("expected section tag '" + std::string(name) + "', found " +
         (isTag ? "tag '" + found + "'" : found) + " (the reader is out of step with the writer)");
  }
}

void ArchiveReader::expectEnd() const {
  if (!atEnd()) {
    throw CheckpointError(source_ + ": " + std::to_string(remaining()) +
                          " payload bytes left unread after " + std::to_string(items_) +
                          " items (the reader reads less than the writer wrote)");
  }
}

// ---------------------------------------------------------------------------------------
// Files

void saveCheckpoint(const std::filesystem::path& path, const ArchiveWriter& writer) {
  const auto& payload = writer.bytes();
  std::string file(kCheckpointHeaderBytes + payload.size(), '\0');
  auto* out = reinterpret_cast<std::byte*>(file.data());
  std::memcpy(out, kCheckpointMagic, 8);
  storeLE<std::uint32_t>(out + 8, kCheckpointVersion);
  storeLE<std::uint32_t>(out + 12, 0);
  storeLE<std::uint64_t>(out + 16, payload.size());
  storeLE<std::uint32_t>(out + 24, crc32(payload.data(), payload.size()));
  storeLE<std::uint32_t>(out + 28, 0);
  if (!payload.empty()) std::memcpy(out + kCheckpointHeaderBytes, payload.data(), payload.size());
  try {
    platform::writeFileAtomic(path, file);
  } catch (const std::runtime_error& e) {
    throw CheckpointError(std::string("cannot save checkpoint: ") + e.what());
  }
}

ArchiveReader loadCheckpoint(const std::filesystem::path& path) {
  std::string file;
  try {
    file = platform::readFile(path);
  } catch (const std::runtime_error& e) {
    throw CheckpointError(std::string("cannot load ") + e.what());
  }
  return parseCheckpoint(file, "checkpoint '" + path.string() + "'");
}

ArchiveReader parseCheckpoint(std::string_view file, const std::string& name) {
  const auto* in = reinterpret_cast<const std::byte*>(file.data());
  if (file.size() < 8 || std::memcmp(in, kCheckpointMagic, 8) != 0) {
    std::string start;
    for (std::size_t i = 0; i < std::min<std::size_t>(8, file.size()); ++i) {
      const char c = file[i];
      start += (c >= 32 && c < 127) ? c : '.';
    }
    throw CheckpointError(name + " is not a kerf checkpoint: it starts with '" + start +
                          "', expected 'KERFCKPT'");
  }
  if (file.size() < kCheckpointHeaderBytes) {
    throw CheckpointError(name + " is truncated: " + std::to_string(file.size()) +
                          " bytes, shorter than the " + std::to_string(kCheckpointHeaderBytes) +
                          "-byte header");
  }
  const auto version = loadLE<std::uint32_t>(in + 8);
  if (version != kCheckpointVersion) {
    throw CheckpointError(name + " has format version " + std::to_string(version) +
                          "; this kerf reads version " + std::to_string(kCheckpointVersion));
  }
  if (loadLE<std::uint32_t>(in + 12) != 0 || loadLE<std::uint32_t>(in + 28) != 0) {
    throw CheckpointError(name + " is corrupt: reserved header bytes are not zero");
  }
  const auto length = loadLE<std::uint64_t>(in + 16);
  const std::size_t have = file.size() - kCheckpointHeaderBytes;
  if (length != have) {
    throw CheckpointError(name + (length > have ? " is truncated" : " has trailing bytes") +
                          ": the header gives a payload of " + std::to_string(length) +
                          " bytes, the file holds " + std::to_string(have));
  }
  const auto stored = loadLE<std::uint32_t>(in + 24);
  const std::uint32_t computed = crc32(in + kCheckpointHeaderBytes, have);
  if (stored != computed) {
    throw CheckpointError(name + " is corrupt: payload CRC-32 is " + hex32(computed) +
                          ", the header says " + hex32(stored));
  }
  std::vector<std::byte> payload(in + kCheckpointHeaderBytes, in + file.size());
  return ArchiveReader(std::move(payload), name);
}

}  // namespace kerf::output
