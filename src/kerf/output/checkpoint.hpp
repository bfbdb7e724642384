#pragma once
// Binary checkpoints for `kerf run --resume`: the simulation state is written
// as a typed archive and read back bit-exact, so a resumed run ends with the same bytes.
//
// File layout (little-endian):
//   "KERFCKPT" | u32 format version | u32 reserved (0) | u64 payload bytes |
//   u32 CRC-32 of the payload | u32 reserved (0) | payload
// Payload: a sequence of items, each  u8 kind | u8 type code | u32 element size |
//   [u64 count for vectors and strings] | raw element bytes.
// The tags let the reader say "expected f64, found i32" instead of reading garbage.
#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "kerf/geom/vec.hpp"

namespace kerf::output {

static_assert(std::endian::native == std::endian::little,
              "checkpoints store raw little-endian bytes");

/// A checkpoint that cannot be written, or read back: missing, not a checkpoint, another
/// format version, truncated, corrupt (checksum), or read with the wrong types.
struct CheckpointError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

inline constexpr char kCheckpointMagic[8] = {'K', 'E', 'R', 'F', 'C', 'K', 'P', 'T'};
// Version 2: structs are stored field by field, without padding (version 1 copied their
// padding bytes, so the same state could give different files). Version 3: step records
// carry the wire's load share, the grain impulse and the wire's removal; events open at a period's
// end are kept.
inline constexpr std::uint32_t kCheckpointVersion = 3;
inline constexpr std::size_t kCheckpointHeaderBytes = 32;

namespace detail {
enum class ItemKind : std::uint8_t { Scalar = 1, Vector = 2, String = 3, Tag = 4 };
/// Type codes: fundamental types and Eigen vectors by name; any other struct (a dense one
/// or a Record) is "blob" and is checked by its size only.
enum class TypeCode : std::uint8_t {
  Blob = 0,
  Bool,
  I8,
  U8,
  I16,
  U16,
  I32,
  U32,
  I64,
  U64,
  F32,
  F64,
  Char,
  Vec3,
  Quat
};
template <class T>
constexpr TypeCode typeCode() {
  using U = std::remove_cv_t<T>;
  if constexpr (std::is_enum_v<U>)
    return typeCode<std::underlying_type_t<U>>();
  else if constexpr (std::is_same_v<U, bool>)
    return TypeCode::Bool;
  else if constexpr (std::is_same_v<U, char>)
    return TypeCode::Char;
  else if constexpr (std::is_floating_point_v<U>)
    return sizeof(U) == 4 ? TypeCode::F32 : TypeCode::F64;
  else if constexpr (std::is_integral_v<U>) {
    constexpr bool s = std::is_signed_v<U>;
    if constexpr (sizeof(U) == 1)
      return s ? TypeCode::I8 : TypeCode::U8;
    else if constexpr (sizeof(U) == 2)
      return s ? TypeCode::I16 : TypeCode::U16;
    else if constexpr (sizeof(U) == 4)
      return s ? TypeCode::I32 : TypeCode::U32;
    else
      return s ? TypeCode::I64 : TypeCode::U64;
  } else
    return TypeCode::Blob;
}
const char* typeName(TypeCode code);
template <class T>
struct IsVector : std::false_type {};
template <class T, class A>
struct IsVector<std::vector<T, A>> : std::true_type {};
// Dense: every byte of the object is a value byte (no padding), so equal values are equal
// bytes and a checkpoint written twice from the same state is the same file. Numbers
// (long double excepted: 6 of its 16 bytes are padding), enums, padding-free structs of
// integers, and arrays of these.
template <class T>
constexpr bool isDense() {
  using U = std::remove_cv_t<std::remove_all_extents_t<T>>;
  if constexpr (std::is_same_v<U, long double>)
    return false;
  else
    return std::is_arithmetic_v<U> || std::is_enum_v<U> ||
           std::has_unique_object_representations_v<U>;
}
/// A struct that names its fields, stored field by field without its padding:
///   template <class S, class F> static void fields(S& s, F&& f) { f(s.a); f(s.b); }
/// (S is the struct or a const struct). Every field must be dense.
template <class T>
concept Record = std::is_class_v<T> && requires(T& t, const T& c) {
  T::fields(t, [](auto&) {});
  T::fields(c, [](const auto&) {});
};
// Raw-copyable: dense, trivially copyable, and not a pointer (an address means nothing on
// resume). A padded struct does not qualify: give it fields() (Record) instead.
template <class T>
concept Raw =
    std::is_trivially_copyable_v<T> && !std::is_pointer_v<T> && !std::is_member_pointer_v<T> &&
    (sizeof(T) <= 0xFFFFFFFFu) && isDense<T>() && !Record<T>;
/// Bytes of a Record's fields, without padding.
template <Record T>
std::size_t recordSize() {
  std::size_t n = 0;
  const T probe{};
  T::fields(probe, [&n](const auto& field) {
    using F = std::remove_cvref_t<decltype(field)>;
    static_assert(isDense<F>() && !std::is_pointer_v<std::remove_all_extents_t<F>>,
                  "a checkpoint record's fields must be numbers, enums or arrays of them");
    n += sizeof(F);
  });
  return n;
}
}  // namespace detail

/// Builds a checkpoint payload in memory: put() values in order, then saveCheckpoint().
class ArchiveWriter {
 public:
  /// A trivially copyable value (number, enum, plain struct), stored bit for bit.
  template <detail::Raw T>
  void put(const T& value) {
    header(detail::ItemKind::Scalar, detail::typeCode<T>(), sizeof(T));
    raw(&value, sizeof(T));
  }
  template <detail::Raw T>
  void put(const std::vector<T>& values) {
    header(detail::ItemKind::Vector, detail::typeCode<T>(), sizeof(T));
    count(values.size());
    raw(values.data(), values.size() * sizeof(T));
  }
  /// A Record, field by field (type "struct", size = the sum of its fields' sizes).
  template <detail::Record T>
  void put(const T& value) {
    header(detail::ItemKind::Scalar, detail::TypeCode::Blob, detail::recordSize<T>());
    fields(value);
  }
  template <detail::Record T>
  void put(const std::vector<T>& values) {
    header(detail::ItemKind::Vector, detail::TypeCode::Blob, detail::recordSize<T>());
    count(values.size());
    for (const T& v : values) fields(v);
  }
  void put(const std::vector<bool>& values);  // packed as one byte per value
  void put(std::string_view text);
  void put(const std::string& text) { put(std::string_view(text)); }
  void put(const char* text) { put(std::string_view(text)); }
  void put(const Vec3& v);
  void put(const Quat& q);
  void put(const std::vector<Vec3>& values);
  void put(const std::vector<Quat>& values);
  /// A named marker that the reader checks with expectTag(): makes a misaligned read
  /// fail with the section name instead of a type error further on.
  void putTag(std::string_view name);

  const std::vector<std::byte>& bytes() const { return bytes_; }
  std::size_t size() const { return bytes_.size(); }
  void clear() { bytes_.clear(); }

 private:
  void header(detail::ItemKind kind, detail::TypeCode code, std::size_t elementSize);
  void count(std::uint64_t n) { raw(&n, sizeof n); }
  void raw(const void* data, std::size_t size);
  template <class T>
  void fields(const T& value) {
    T::fields(value, [this](const auto& field) { raw(&field, sizeof field); });
  }
  std::vector<std::byte> bytes_;
};

/// Reads a payload back in the order it was written. Every get() checks the item's kind,
/// type and size and throws CheckpointError (naming the item index and offset) on a
/// mismatch or when the payload ends early.
class ArchiveReader {
 public:
  explicit ArchiveReader(std::vector<std::byte> payload, std::string source = "checkpoint");

  /// get<double>(), get<std::vector<int>>(), get<std::string>(), get<Vec3>(), ...
  template <class T>
  T get() {
    T value{};
    get(value);
    return value;
  }
  template <detail::Raw T>
  void get(T& out) {
    expectHeader(detail::ItemKind::Scalar, detail::typeCode<T>(), sizeof(T));
    raw(&out, sizeof(T));
  }
  template <detail::Raw T>
  void get(std::vector<T>& out) {
    expectHeader(detail::ItemKind::Vector, detail::typeCode<T>(), sizeof(T));
    out.resize(count(sizeof(T)));
    raw(out.data(), out.size() * sizeof(T));
  }
  template <detail::Record T>
  void get(T& out) {
    expectHeader(detail::ItemKind::Scalar, detail::TypeCode::Blob, detail::recordSize<T>());
    fields(out);
  }
  template <detail::Record T>
  void get(std::vector<T>& out) {
    const std::size_t size = detail::recordSize<T>();
    expectHeader(detail::ItemKind::Vector, detail::TypeCode::Blob, size);
    out.assign(count(size), T{});
    for (T& v : out) fields(v);
  }
  void get(std::vector<bool>& out);
  void get(std::string& out);
  void get(Vec3& out);
  void get(Quat& out);
  void get(std::vector<Vec3>& out);
  void get(std::vector<Quat>& out);
  /// Throws unless the next item is the tag `name` written by putTag().
  void expectTag(std::string_view name);

  std::size_t remaining() const { return payload_.size() - pos_; }
  bool atEnd() const { return pos_ == payload_.size(); }
  /// Throws when bytes are left over (a reader that reads less than was written).
  void expectEnd() const;

 private:
  void expectHeader(detail::ItemKind kind, detail::TypeCode code, std::size_t elementSize);
  std::uint64_t count(std::size_t elementSize);
  void raw(void* out, std::size_t size);
  template <class T>
  void fields(T& value) {
    T::fields(value, [this](auto& field) { raw(&field, sizeof field); });
  }
  [[noreturn]] void fail(const std::string& what) const;
  std::vector<std::byte> payload_;
  std::string source_;
  std::size_t pos_ = 0;
  std::size_t itemStart_ = 0;
  std::size_t items_ = 0;
};

/// Adapters for a `serialize(Ar&)` that calls ar(field) for each field in order (the
/// simulation core knows no file format): ArchiveSaver puts, ArchiveLoader gets. Fixed
/// arrays travel as vectors and are checked for their length.
struct ArchiveSaver {
  ArchiveWriter& w;
  template <class T>
  void operator()(const T& v) {
    w.put(v);
  }
  template <class T, std::size_t N>
  void operator()(const std::array<T, N>& v) {
    w.put(std::vector<T>(v.begin(), v.end()));
  }
};
struct ArchiveLoader {
  ArchiveReader& r;
  template <class T>
  void operator()(T& v) {
    r.get(v);
  }
  template <class T, std::size_t N>
  void operator()(std::array<T, N>& v) {
    std::vector<T> tmp;
    r.get(tmp);
    if (tmp.size() != N) throw CheckpointError("checkpoint: array of the wrong length");
    std::copy(tmp.begin(), tmp.end(), v.begin());
  }
};

/// CRC-32 (IEEE 802.3) of `size` bytes: zlib's crc32.
std::uint32_t crc32(const void* data, std::size_t size);

/// Writes header + payload atomically (writeFileAtomic): after a crash at any point the
/// file holds either the previous checkpoint or this one. Throws CheckpointError.
void saveCheckpoint(const std::filesystem::path& path, const ArchiveWriter& writer);
/// Reads `path` and checks magic, format version, payload length and checksum; throws
/// CheckpointError with a message saying which check failed and the values found.
ArchiveReader loadCheckpoint(const std::filesystem::path& path);
/// The checks of loadCheckpoint() on bytes already in memory; `source` names them in
/// messages (loadCheckpoint passes "checkpoint '<path>'").
ArchiveReader parseCheckpoint(std::string_view file, const std::string& source = "checkpoint");

}  // namespace kerf::output
