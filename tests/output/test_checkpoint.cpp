// Binary checkpoint archive (src/kerf/output/checkpoint.hpp).
#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "common/error_of.hpp"
#include "common/temp_dir.hpp"
#include "kerf/output/checkpoint.hpp"
#include "kerf/output/table.hpp"

namespace fs = std::filesystem;
using namespace kerf;
using namespace kerf;
using namespace kerf::output;

namespace {

class CheckpointTest : public ::kerf::testing::TempDirTest {
 protected:
  CheckpointTest() : TempDirTest("ckpt") {}
};

enum class Phase : std::uint8_t { Dem = 3, Removal = 7 };
// A padded struct (4 bytes after `step`): stored field by field, so its padding, whatever
// it holds, never reaches the file.
struct Counters {
  std::int32_t step;
  double time_s;
  std::uint64_t events;
  template <class S, class F>
  static void fields(S& s, F&& f) {
    f(s.step);
    f(s.time_s);
    f(s.events);
  }
};
// A dense struct (no padding): stored as one blob.
struct Ids {
  std::int32_t grain, partition;
  std::uint64_t event;
};
static_assert(detail::Raw<Ids>);
struct Padded {
  std::int32_t step;
  double time_s;
};
// A padded struct without fields() cannot be written: its padding bytes are indeterminate.
static_assert(!detail::Raw<Padded> && !detail::Record<Padded>);
static_assert(detail::Record<Counters> && !detail::Raw<Counters>);
static_assert(!detail::Raw<long double>);  // 6 bytes of padding on x86-64

// Writes bytes as they are (no fsync: the corruption loops write hundreds of files).
void writeRaw(const fs::path& file, std::string_view bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// The bits of a double: bit-exact means equal bits (NaN payloads and -0.0 included).
std::uint64_t bits(double v) {
  return std::bit_cast<std::uint64_t>(v);
}

void writeEverything(ArchiveWriter& w) {
  w.putTag("header");
  w.put(true);
  w.put(static_cast<std::int8_t>(-7));
  w.put(static_cast<std::uint16_t>(65535));
  w.put(-123456789);
  w.put(std::numeric_limits<std::uint64_t>::max());
  w.put(1.0f / 3.0f);
  w.put(-0.0);
  w.put(std::bit_cast<double>(0x7ff8dead0000beefULL));  // a NaN with a payload
  w.put(Phase::Removal);
  w.put(Counters{42, 1.25e-3, 99});
  w.put(Ids{7, -3, 1ull << 40});
  w.put(std::vector<Counters>{{1, 0.5, 2}, {-1, -0.0, 0}});
  w.put(std::string("F800 grains, \0 inside", 21));
  w.put(std::string());
  w.putTag("grains");
  w.put(std::vector<double>{1.0 / 3.0, -1e-300, 6.02e23});
  w.put(std::vector<std::int32_t>{});
  w.put(std::vector<bool>{true, false, true, true});
  w.put(Vec3(0.1, -0.2, 1.0 / 7.0));
  w.put(Quat(Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized())));
  w.put(std::vector<Vec3>{Vec3(1, 2, 3), Vec3(-4e-6, 5e-6, 6e-6)});
  w.put(std::vector<Quat>{Quat::Identity(), Quat(0.5, 0.5, 0.5, 0.5)});
}

fs::path saved(const fs::path& dir) {
  ArchiveWriter w;
  writeEverything(w);
  const fs::path file = dir / "state.ckpt";
  saveCheckpoint(file, w);
  return file;
}

}  // namespace

TEST_F(CheckpointTest, EverySupportedTypeRoundTripsBitExact) {
  const fs::path file = saved(dir_);
  ArchiveReader r = loadCheckpoint(file);
  r.expectTag("header");
  EXPECT_EQ(r.get<bool>(), true);
  EXPECT_EQ(r.get<std::int8_t>(), -7);
  EXPECT_EQ(r.get<std::uint16_t>(), 65535);
  EXPECT_EQ(r.get<int>(), -123456789);
  EXPECT_EQ(r.get<std::uint64_t>(), std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(std::bit_cast<std::uint32_t>(r.get<float>()),
            std::bit_cast<std::uint32_t>(1.0f / 3.0f));
  EXPECT_EQ(bits(r.get<double>()), bits(-0.0));
  EXPECT_EQ(bits(r.get<double>()), 0x7ff8dead0000beefULL);
  EXPECT_EQ(r.get<Phase>(), Phase::Removal);
  const auto c = r.get<Counters>();
  EXPECT_EQ(c.step, 42);
  EXPECT_EQ(bits(c.time_s), bits(1.25e-3));
  EXPECT_EQ(c.events, 99u);
  const auto ids = r.get<Ids>();
  EXPECT_EQ(ids.grain, 7);
  EXPECT_EQ(ids.partition, -3);
  EXPECT_EQ(ids.event, 1ull << 40);
  const auto cs = r.get<std::vector<Counters>>();
  ASSERT_EQ(cs.size(), 2u);
  EXPECT_EQ(cs[0].step, 1);
  EXPECT_EQ(cs[1].step, -1);
  EXPECT_EQ(bits(cs[1].time_s), bits(-0.0));
  EXPECT_EQ(r.get<std::string>(), std::string("F800 grains, \0 inside", 21));
  EXPECT_EQ(r.get<std::string>(), "");
  r.expectTag("grains");
  const auto d = r.get<std::vector<double>>();
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(bits(d[0]), bits(1.0 / 3.0));
  EXPECT_EQ(bits(d[1]), bits(-1e-300));
  EXPECT_EQ(bits(d[2]), bits(6.02e23));
  EXPECT_TRUE(r.get<std::vector<std::int32_t>>().empty());
  EXPECT_EQ(r.get<std::vector<bool>>(), (std::vector<bool>{true, false, true, true}));
  const Vec3 v = r.get<Vec3>();
  EXPECT_EQ(bits(v.x()), bits(0.1));
  EXPECT_EQ(bits(v.y()), bits(-0.2));
  EXPECT_EQ(bits(v.z()), bits(1.0 / 7.0));
  const Quat q = r.get<Quat>();
  const Quat qRef(Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()));
  for (int i = 0; i < 4; ++i) EXPECT_EQ(bits(q.coeffs()[i]), bits(qRef.coeffs()[i]));
  const auto vs = r.get<std::vector<Vec3>>();
  ASSERT_EQ(vs.size(), 2u);
  EXPECT_EQ(bits(vs[1].x()), bits(-4e-6));
  EXPECT_EQ(bits(vs[1].z()), bits(6e-6));
  const auto qs = r.get<std::vector<Quat>>();
  ASSERT_EQ(qs.size(), 2u);
  EXPECT_EQ(qs[1].w(), 0.5);
  EXPECT_EQ(qs[0].w(), 1.0);
  EXPECT_TRUE(r.atEnd());
  EXPECT_NO_THROW(r.expectEnd());
  // Saving the same state twice gives the same bytes (a resumed run compares bytes).
  const std::string first = platform::readFile(file);
  saved(dir_);
  EXPECT_EQ(platform::readFile(file), first);
}

TEST_F(CheckpointTest, PaddingBytesNeverReachTheFile) {
  // The same values in two objects whose padding holds different garbage.
  auto bytesOf = [](unsigned char garbage) {
    alignas(Counters) unsigned char store[2][sizeof(Counters)];
    std::memset(store, garbage, sizeof store);
    std::vector<Counters> v(2);
    for (int i = 0; i < 2; ++i) std::memcpy(&v[i], store[i], sizeof(Counters));
    v[0].step = 3;
    v[0].time_s = 0.25;
    v[0].events = 8;
    v[1].step = -4;
    v[1].time_s = 1e-9;
    v[1].events = 0;
    ArchiveWriter w;
    w.put(v[0]);
    w.put(v);
    return std::string(reinterpret_cast<const char*>(w.bytes().data()), w.size());
  };
  const std::string a = bytesOf(0xAA), b = bytesOf(0x55);
  EXPECT_EQ(a, b);
  // 4 + 8 + 8 bytes per record, not sizeof(Counters) = 24.
  ASSERT_EQ(sizeof(Counters), 24u);
  EXPECT_EQ(a.size(), (6u + 20u) + (6u + 8u + 2u * 20u));
  EXPECT_EQ(a.find(static_cast<char>(0xAA)), std::string::npos);
}

TEST_F(CheckpointTest, FileLayoutIsTheDocumentedOne) {
  ArchiveWriter w;
  w.put(std::int32_t{5});
  const fs::path file = dir_ / "one.ckpt";
  saveCheckpoint(file, w);
  const std::string bytes = platform::readFile(file);
  // 32-byte header + item header (kind, type, u32 size) + 4 value bytes.
  ASSERT_EQ(bytes.size(), 32u + 6u + 4u);
  EXPECT_EQ(bytes.substr(0, 8), "KERFCKPT");
  EXPECT_EQ(static_cast<unsigned char>(bytes[8]), kCheckpointVersion);
  EXPECT_EQ(static_cast<unsigned char>(bytes[16]), 10u);  // payload length, little-endian
  // CRC-32 check value of "123456789" (the standard test vector for CRC-32/ISO-HDLC).
  EXPECT_EQ(crc32("123456789", 9), 0xCBF43926u);
}

TEST_F(CheckpointTest, TypeMismatchAndOverreadAreReported) {
  ArchiveReader r = loadCheckpoint(saved(dir_));
  r.expectTag("header");
  // Next is a bool: reading a double must fail and say what was found.
  std::string msg = kerf::testing::errorOf<CheckpointError>([&] { (void)r.get<double>(); });
  EXPECT_NE(msg.find("expected a value of f64"), std::string::npos) << msg;
  EXPECT_NE(msg.find("found a value of bool"), std::string::npos) << msg;

  ArchiveReader r2 = loadCheckpoint(saved(dir_));
  msg = kerf::testing::errorOf<CheckpointError>([&] { r2.expectTag("grains"); });
  EXPECT_NE(msg.find("expected section tag 'grains', found tag 'header'"), std::string::npos)
      << msg;

  // Same size, other type (i32 vs f32) and vector vs scalar are mismatches too.
  ArchiveWriter w;
  w.put(std::int32_t{1});
  w.put(std::vector<double>{1.0});
  ArchiveReader r3(w.bytes());
  EXPECT_NE(
      kerf::testing::errorOf<CheckpointError>([&] { (void)r3.get<float>(); }).find("type mismatch"),
      std::string::npos);
  ArchiveReader r4(w.bytes());
  (void)r4.get<std::int32_t>();
  EXPECT_NE(kerf::testing::errorOf<CheckpointError>([&] {
              (void)r4.get<double>();
            }).find("found a vector of f64"),
            std::string::npos);
  ArchiveReader r5(w.bytes());
  (void)r5.get<std::int32_t>();
  EXPECT_NE(kerf::testing::errorOf<CheckpointError>([&] { r5.expectEnd(); }).find("left unread"),
            std::string::npos);
  (void)r5.get<std::vector<double>>();
  EXPECT_NE(
      kerf::testing::errorOf<CheckpointError>([&] { (void)r5.get<int>(); }).find("payload ends"),
      std::string::npos);
}

TEST_F(CheckpointTest, TruncatedFileIsRejectedAtEveryLength) {
  const fs::path file = saved(dir_);
  const std::string good = platform::readFile(file);
  // Every proper prefix (a crash while a non-atomic writer was at it) must be refused;
  // checked in memory (parseCheckpoint is what loadCheckpoint runs on the file's bytes).
  for (std::size_t len = 0; len < good.size(); ++len) {
    const std::string msg = kerf::testing::errorOf<CheckpointError>(
        [&] { (void)parseCheckpoint(std::string_view(good).substr(0, len)); });
    ASSERT_FALSE(msg.empty()) << "prefix of " << len << " bytes accepted";
    if (len >= 8) {  // past the magic: a length check fails
      EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
    }
  }
  // And one truncated file on disk, through loadCheckpoint, named in the message.
  const fs::path cut = dir_ / "cut.ckpt";
  writeRaw(cut, std::string_view(good).substr(0, good.size() - 3));
  const std::string msg =
      kerf::testing::errorOf<CheckpointError>([&] { (void)loadCheckpoint(cut); });
  EXPECT_NE(msg.find("cut.ckpt"), std::string::npos) << msg;
  EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
  EXPECT_NE(kerf::testing::errorOf<CheckpointError>([&] {
              (void)loadCheckpoint(dir_ / "absent.ckpt");
            }).find("absent.ckpt"),
            std::string::npos);
}

TEST_F(CheckpointTest, EveryFlippedByteIsRejected) {
  const std::string good = platform::readFile(saved(dir_));
  // Flipping any single byte, header or payload, must be detected: CRC-32 catches every
  // error burst up to 32 bits, the header fields are each checked.
  for (std::size_t i = 0; i < good.size(); ++i) {
    std::string b = good;
    b[i] = static_cast<char>(b[i] ^ 0x5A);
    const std::string msg =
        kerf::testing::errorOf<CheckpointError>([&] { (void)parseCheckpoint(b); });
    ASSERT_FALSE(msg.empty()) << "flip at byte " << i << " accepted";
    if (i >= kCheckpointHeaderBytes) {
      EXPECT_NE(msg.find("CRC-32"), std::string::npos) << msg;
    }
  }
  // Control: the unflipped bytes parse (so the loop above tests the checks, not a bug
  // that refuses everything).
  EXPECT_NO_THROW((void)parseCheckpoint(good));
}

TEST_F(CheckpointTest, WrongMagicAndVersionHaveClearMessages) {
  const fs::path file = saved(dir_);
  std::string b = platform::readFile(file);
  b.replace(0, 8, "PNGFILE!");
  platform::writeFileAtomic(file, b);
  std::string msg = kerf::testing::errorOf<CheckpointError>([&] { (void)loadCheckpoint(file); });
  EXPECT_NE(msg.find("not a kerf checkpoint"), std::string::npos) << msg;
  EXPECT_NE(msg.find("PNGFILE!"), std::string::npos) << msg;

  b.replace(0, 8, "KERFCKPT");
  b[8] = 9;  // version 9
  platform::writeFileAtomic(file, b);
  msg = kerf::testing::errorOf<CheckpointError>([&] { (void)loadCheckpoint(file); });
  EXPECT_NE(msg.find("format version 9"), std::string::npos) << msg;
}

TEST_F(CheckpointTest, StaleTempFromACrashDoesNotMatter) {
  const fs::path file = saved(dir_);
  const std::string good = platform::readFile(file);
  // A crash during the next save leaves a half-written temp file beside the checkpoint;
  // the checkpoint itself is the previous one, intact.
  const fs::path stale = file.string() + ".tmp." + std::to_string(::getpid() + 1);
  {
    std::string half = good.substr(0, good.size() / 2);
    FILE* f = std::fopen(stale.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::fwrite(half.data(), 1, half.size(), f);
    std::fclose(f);
  }
  const fs::path ownTemp = file.string() + ".tmp." + std::to_string(::getpid());
  {
    FILE* f = std::fopen(ownTemp.c_str(), "wb");  // even one with our own pid
    ASSERT_NE(f, nullptr);
    std::fputs("garbage", f);
    std::fclose(f);
  }
  ArchiveReader r = loadCheckpoint(file);
  r.expectTag("header");
  EXPECT_TRUE(r.get<bool>());
  // The next save overwrites our own stale temp and replaces the checkpoint cleanly.
  ArchiveWriter w;
  w.put(2.5);
  saveCheckpoint(file, w);
  EXPECT_EQ(loadCheckpoint(file).get<double>(), 2.5);
  EXPECT_FALSE(fs::exists(ownTemp));
  EXPECT_TRUE(fs::exists(stale));  // another process's temp is not ours to remove
}

TEST(CheckpointCompatibility, ACheckpointWrittenBeforeZlibStillPassesItsCrc) {
  // tests/output/data/checkpoint_8562e2a.kerf: the checkpoint of a 2-step tiny run (3 grains)
  // written by kerf 8562e2a, whose CRC-32 was its own table (polynomial 0xEDB88320). zlib's
  // crc32 must give the stored value, so every checkpoint written before still loads.
  const std::string file = platform::readFile(fs::path(KERF_SOURCE_DIR) / "tests" / "output" /
                                              "data" / "checkpoint_8562e2a.kerf");
  ASSERT_GT(file.size(), kCheckpointHeaderBytes);
  std::uint32_t stored = 0;
  std::memcpy(&stored, file.data() + 24, sizeof stored);
  EXPECT_EQ(crc32(file.data() + kCheckpointHeaderBytes, file.size() - kCheckpointHeaderBytes),
            stored);
  // The whole header check too. The CRC covers the payload only, so a later format version
  // (a new field) is read here under this kerf's version number: what is tested is the
  // checksum, not the payload's layout.
  std::string same = file;
  const std::uint32_t version = kCheckpointVersion;
  std::memcpy(same.data() + 8, &version, sizeof version);
  ArchiveReader r = parseCheckpoint(same, "checkpoint_8562e2a.kerf");
  EXPECT_NO_THROW(r.expectTag("kerf-run"));
  // One flipped payload bit is caught: the check is real.
  same[kCheckpointHeaderBytes + 100] ^= 0x01;
  EXPECT_THROW((void)parseCheckpoint(same, "flipped"), CheckpointError);
}
