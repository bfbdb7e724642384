// CSV writer/reader and the atomic file write (src/kerf/output/table.hpp).
#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <random>

#include "common/temp_dir.hpp"
#include "kerf/output/table.hpp"

namespace fs = std::filesystem;
using namespace kerf;
using namespace kerf::output;

namespace {

// A fresh directory per test, removed afterwards.
class TableTest : public ::kerf::testing::TempDirTest {
 protected:
  TableTest() : TempDirTest("table") {}
};

const std::vector<std::string> kSteps = {"step", "time_s", "kerf_width_um", "note"};

}  // namespace

TEST_F(TableTest, DoublesRoundTripBitExact) {
  // Values whose shortest decimal forms are long or unusual: the file must give back the
  // same bits, not "close" values (a resumed run compares bytes).
  std::vector<double> values = {0.1,
                                1.0 / 3.0,
                                -2.5e-308,
                                std::numeric_limits<double>::denorm_min(),
                                std::numeric_limits<double>::max(),
                                std::numeric_limits<double>::lowest(),
                                std::numeric_limits<double>::epsilon(),
                                -0.0,
                                123456789.123456789,
                                std::numeric_limits<double>::infinity(),
                                -std::numeric_limits<double>::infinity()};
  std::mt19937_64 rng(42);
  for (int i = 0; i < 500; ++i) {
    double v = std::bit_cast<double>(rng());
    if (std::isfinite(v)) values.push_back(v);
  }
  const fs::path file = dir_ / "values.csv";
  {
    CsvWriter w(file, {"i", "value_m"});
    for (std::size_t i = 0; i < values.size(); ++i) w.writeRow({i, values[i]});
    EXPECT_EQ(w.rowCount(), values.size());
  }
  const CsvReader r(file);
  ASSERT_EQ(r.rowCount(), values.size());
  const auto back = r.numbers("value_m");
  for (std::size_t i = 0; i < values.size(); ++i) {
    EXPECT_EQ(std::bit_cast<std::uint64_t>(back[i]), std::bit_cast<std::uint64_t>(values[i]))
        << "row " << i << " text '" << r.text(i, "value_m") << "'";
  }
  // NaN reads back as NaN (its payload is not kept, which no output relies on).
  {
    CsvWriter w(file, {"x"});
    w.writeRow({std::numeric_limits<double>::quiet_NaN()});
  }
  EXPECT_TRUE(std::isnan(CsvReader(file).number(0, "x")));
}

TEST_F(TableTest, HeaderRowsAndTextExactlyAsWritten) {
  const fs::path file = dir_ / "steps.csv";
  {
    CsvWriter w(file, kSteps);
    w.writeRow({1, 2.5e-5, 160.25, "plain"});
    w.add(2).add(5e-5).add(161.0).add(std::string("needs, \"quotes\"")).endRow();
    w.writeRow({3, 7.5e-5, 0.1, ""});
  }
  // The exact bytes: integers as integers, shortest doubles, RFC 4180 quoting.
  EXPECT_EQ(platform::readFile(file),
            "step,time_s,kerf_width_um,note\n"
            "1,2.5e-05,160.25,plain\n"
            "2,5e-05,161,\"needs, \"\"quotes\"\"\"\n"
            "3,7.5e-05,0.1,\"\"\n");
  const CsvReader r(file);
  EXPECT_EQ(r.columns(), kSteps);
  EXPECT_EQ(r.rowCount(), 3u);
  EXPECT_EQ(r.numbers("step"), (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(r.strings("note"), (std::vector<std::string>{"plain", "needs, \"quotes\"", ""}));
  EXPECT_DOUBLE_EQ(r.number(1, "kerf_width_um"), 161.0);
}

TEST_F(TableTest, WrongRowSizeAndUnknownColumnAreErrors) {
  const fs::path file = dir_ / "t.csv";
  CsvWriter w(file, {"a", "b"});
  EXPECT_THROW(w.writeRow({1}), CsvError);
  EXPECT_THROW(w.writeRow({1, 2, 3}), CsvError);
  w.writeRow({1, 2});  // a failed row leaves nothing behind
  EXPECT_EQ(platform::readFile(file), "a,b\n1,2\n");
  const CsvReader r(file);
  try {
    (void)r.numbers("c");
    FAIL() << "no error for an unknown column";
  } catch (const CsvError& e) {
    EXPECT_NE(std::string(e.what()).find("no column 'c'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(CsvReader::fromString("a,b\n1,2\n3\n"), CsvError);
  EXPECT_THROW(CsvReader::fromString(""), CsvError);
  EXPECT_THROW((void)CsvReader::fromString("a\nxyz\n").numbers("a"), CsvError);
}

TEST_F(TableTest, RowsAreOnDiskAsSoonAsWritten) {
  // A crash must leave every completed row: read the file while the writer is open.
  const fs::path file = dir_ / "live.csv";
  CsvWriter w(file, {"step", "x_um"});
  for (int i = 1; i <= 3; ++i) {
    w.writeRow({i, 0.5 * i});
    EXPECT_EQ(CsvReader(file).rowCount(), static_cast<std::size_t>(i));
  }
}

TEST_F(TableTest, AppendChecksHeaderAndDropsCutRow) {
  const fs::path file = dir_ / "steps.csv";
  {
    CsvWriter w(file, kSteps);
    w.writeRow({1, 1e-5, 100.0, "a"});
    w.writeRow({2, 2e-5, 101.0, "b"});
  }
  // Simulate a crash in the middle of a row.
  {
    std::string text = platform::readFile(file) + "3,3e-05,10";
    platform::writeFileAtomic(file, text);
  }
  {
    CsvWriter w = CsvWriter::append(file, kSteps);
    EXPECT_EQ(w.rowCount(), 2u);
    w.writeRow({3, 3e-5, 102.0, "c"});
  }
  EXPECT_EQ(platform::readFile(file),
            "step,time_s,kerf_width_um,note\n1,1e-05,100,a\n2,2e-05,101,b\n3,3e-05,102,c\n");
  // A different header is refused, naming both, and the file is untouched.
  const std::string before = platform::readFile(file);
  try {
    CsvWriter::append(file, {"step", "time_s", "kerf_width_mm", "note"});
    FAIL() << "header mismatch accepted";
  } catch (const CsvError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("kerf_width_um"), std::string::npos) << msg;
    EXPECT_NE(msg.find("kerf_width_mm"), std::string::npos) << msg;
  }
  EXPECT_EQ(platform::readFile(file), before);
  // A missing file is created with its header.
  {
    CsvWriter w = CsvWriter::append(dir_ / "new.csv", {"a"});
    w.writeRow({1});
  }
  EXPECT_EQ(platform::readFile(dir_ / "new.csv"), "a\n1\n");
}

TEST_F(TableTest, ResumeKeepsOnlyRowsUpToTheCheckpoint) {
  const fs::path file = dir_ / "partitions.csv";
  const std::vector<std::string> cols = {"step", "partition", "rate_um_s"};
  {
    CsvWriter w(file, cols);
    for (int step = 1; step <= 4; ++step)
      for (int p = 1; p <= 3; ++p) w.writeRow({step, p, 0.25 * step * p});
  }
  const std::string full = platform::readFile(file);
  // Checkpoint after step 2: rows of steps 3 and 4 were written after it.
  {
    CsvWriter w = CsvWriter::resumeUpTo(file, cols, "step", 2.0);
    EXPECT_EQ(w.rowCount(), 6u);
    for (int step = 3; step <= 4; ++step)
      for (int p = 1; p <= 3; ++p) w.writeRow({step, p, 0.25 * step * p});
  }
  EXPECT_EQ(platform::readFile(file), full);  // the resumed file has the uninterrupted bytes
  {
    CsvWriter w = CsvWriter::resume(file, cols, 4);
    EXPECT_EQ(w.rowCount(), 4u);
  }
  EXPECT_EQ(CsvReader(file).rowCount(), 4u);
  EXPECT_THROW(CsvWriter::resume(file, cols, 5), CsvError);  // rows are missing
  EXPECT_THROW(CsvWriter::resumeUpTo(file, cols, "nope", 1.0), CsvError);
}

TEST_F(TableTest, WriteFileAtomicReplacesWholeFileAndLeavesNoTemp) {
  const fs::path file = dir_ / "summary.json";
  platform::writeFileAtomic(file, "old contents");
  platform::writeFileAtomic(file, "new");
  EXPECT_EQ(platform::readFile(file), "new");
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir_)) {
    ++entries;
    EXPECT_EQ(e.path().filename(), "summary.json");
  }
  EXPECT_EQ(entries, 1u);
  // Into a directory that does not exist: an error naming the path.
  try {
    platform::writeFileAtomic(dir_ / "missing" / "x.txt", "x");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos) << e.what();
  }
}

TEST_F(TableTest, InMemoryTableHasTheFileWritersBytes) {
  // One writer, two targets: the table built in memory (sweep.csv, grains.csv) is byte for
  // byte what the file writer writes for the same rows, quoting included.
  const fs::path file = dir_ / "steps.csv";
  {
    CsvWriter w(file, kSteps);
    w.writeRow({1, 0.1, 184.7, "plain"});
    w.writeRow({2, 1e-300, -0.0, "with, comma and \"quotes\""});
  }
  CsvWriter m = CsvWriter::inMemory(kSteps, "steps.csv");
  m.writeRow({1, 0.1, 184.7, "plain"});
  m.writeRow({2, 1e-300, -0.0, "with, comma and \"quotes\""});
  EXPECT_EQ(m.text(), platform::readFile(file));
  EXPECT_EQ(m.rowCount(), 2u);
  EXPECT_THROW(m.writeRow({3, 0.2}), CsvError);  // a row must fill the header
}

TEST_F(TableTest, RoundedValuesArePrintfsSignificantDigits) {
  // grains.csv keeps its 6 significant digits (%.6g), as before it was written by CsvWriter.
  for (double v : {184.7123456, 1.0, 0.000123456789, 1234567.0, 1e-300, -2.5e17, 0.0}) {
    std::string s;
    CsvValue::rounded(v, 6).appendTo(s);
    char ref[64];
    std::snprintf(ref, sizeof ref, "%.6g", v);
    EXPECT_EQ(s, ref) << v;
  }
}
