// `kerf grains` run as a user runs it: files, their contents, exit codes, messages.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "common/kerf_cli.hpp"
#include "kerf/output/table.hpp"

namespace {

using Result = ::kerf::testing::CliResult;
std::filesystem::path workDir() {
  return ::kerf::testing::processDir("grains_cmd");
}
std::string slurp(const std::filesystem::path& p) {
  return ::kerf::platform::readFile(p);
}
Result runKerf(const std::string& args) {
  return ::kerf::testing::runKerfCli(args);
}

std::vector<std::vector<std::string>> readCsv(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

}  // namespace

TEST(GrainsCommand, WritesTableShapesAndSummary) {
  const auto out = workDir() / "f800";
  const Result r = runKerf("grains --grit F800 --shape normal --count 300 --seed 5 --out '" +
                           out.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;

  const auto rows = readCsv(out / "grains.csv");
  ASSERT_EQ(rows.size(), 301u);
  const std::vector<std::string> header = {"id",         "shape",           "d_eq_um",
                                           "volume_um3", "circumradius_um", "faces",
                                           "vertices",   "aspect_ratio"};
  EXPECT_EQ(rows[0], header);
  long faceSum = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), 8u);
    EXPECT_EQ(std::stoi(rows[i][0]), static_cast<int>(i - 1));
    EXPECT_EQ(rows[i][1], "normal");
    const double d = std::stod(rows[i][2]), v = std::stod(rows[i][3]);
    // FEPA F800 limits, and the volume of the sphere of that diameter: 6 digits printed,
    // so d^3 carries up to 3 x 5e-6 and V 5e-6 of rounding.
    EXPECT_GE(d, 2.0);
    EXPECT_LE(d, 14.0);
    EXPECT_NEAR(v, std::numbers::pi / 6.0 * d * d * d, 2.5e-5 * v);
    EXPECT_GT(std::stod(rows[i][4]), d / 2);  // circumscribed radius > equivalent radius
    const int faces = std::stoi(rows[i][5]), verts = std::stoi(rows[i][6]);
    EXPECT_GE(faces, 6);
    EXPECT_LE(faces, 14);
    EXPECT_GE(verts, 8);
    EXPECT_GE(std::stod(rows[i][7]), 1.0);
    faceSum += faces;
  }

  const auto j = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(j["count"], 300);
  EXPECT_EQ(j["grit"], "F800");
  EXPECT_EQ(j["fepa_limits_um"]["ds3_max"], 14.0);
  EXPECT_EQ(j["fepa_limits_um"]["ds50"], 6.5);
  EXPECT_EQ(j["fepa_limits_um"]["ds94_min"], 2.0);
  const double ds3 = j["d_eq_um_ds3"], ds50 = j["d_eq_um_ds50"], ds94 = j["d_eq_um_ds94"];
  EXPECT_LT(ds94, ds50);
  EXPECT_LT(ds50, ds3);
  EXPECT_LE(ds3, 14.0);
  EXPECT_GE(ds94, 2.0);
  // Median of 300 draws: sampling error ~1.25 sigma_ln / sqrt(300) = 3 %, truncation -1.4 %.
  EXPECT_NEAR(ds50, 6.5, 0.12 * 6.5);
  EXPECT_GT(j["mean_aspect_ratio"].get<double>(), 1.0);

  // The VTK file holds every face of every grain, with the three cell fields.
  const std::string vtp = slurp(out / "grains.vtp");
  EXPECT_NE(vtp.find("<VTKFile type=\"PolyData\""), std::string::npos);
  EXPECT_NE(vtp.find("NumberOfPolys=\"" + std::to_string(faceSum) + "\""), std::string::npos);
  for (const char* field : {"Name=\"id\"", "Name=\"d_eq_um\"", "Name=\"shape\""})
    EXPECT_NE(vtp.find(field), std::string::npos) << field;
}

TEST(GrainsCommand, SameSeedSameFilesOtherSeedOtherGrains) {
  const auto a = workDir() / "seedA", b = workDir() / "seedB", c = workDir() / "seedC";
  ASSERT_EQ(runKerf("grains --shape mixture --count 40 --seed 9 --out '" + a.string() + "'").code,
            0);
  ASSERT_EQ(runKerf("grains --shape mixture --count 40 --seed 9 --out '" + b.string() + "'").code,
            0);
  ASSERT_EQ(runKerf("grains --shape mixture --count 40 --seed 10 --out '" + c.string() + "'").code,
            0);
  EXPECT_EQ(slurp(a / "grains.csv"), slurp(b / "grains.csv"));
  EXPECT_EQ(slurp(a / "grains.vtp"), slurp(b / "grains.vtp"));
  EXPECT_NE(slurp(a / "grains.csv"), slurp(c / "grains.csv"));
}

TEST(GrainsCommand, ProlateGrainsAreLongerThanNormalOnes) {
  const auto n = workDir() / "normal", p = workDir() / "prolate";
  ASSERT_EQ(runKerf("grains --shape normal --count 300 --out '" + n.string() + "'").code, 0);
  ASSERT_EQ(runKerf("grains --shape prolate --count 300 --out '" + p.string() + "'").code, 0);
  const double arN = nlohmann::json::parse(slurp(n / "summary.json"))["mean_aspect_ratio"];
  const double arP = nlohmann::json::parse(slurp(p / "summary.json"))["mean_aspect_ratio"];
  // Means 1.43 and 1.54 with a spread of 0.14-0.20 per grain (tests/geom/test_grains.cpp):
  // the standard error of the difference over 300 grains each is 0.014.
  EXPECT_GT(arP, arN + 0.05);
}

TEST(GrainsCommand, BadArgumentsExitWithCode2AndSayWhatIsAllowed) {
  const auto out = workDir() / "bad";
  struct Case {
    std::string args, mustMention1, mustMention2;
  };
  for (const Case& c :
       {Case{"--grit F9999", "--grit", "F800"}, Case{"--grit F9999", "F9999", "F1200"},
        Case{"--count 0", "--count", "1 to"}, Case{"--count -5", "--count", "-5"},
        Case{"--shape cubic", "--shape", "mixture"}, Case{"--shape cubic", "cubic", "prolate"}}) {
    const Result r = runKerf("grains " + c.args + " --out '" + out.string() + "'");
    EXPECT_EQ(r.code, 2) << c.args;
    EXPECT_NE(r.err.find(c.mustMention1), std::string::npos) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.mustMention2), std::string::npos) << c.args << ": " << r.err;
  }
  // Not a number at all: CLI11 rejects it, also with code 2.
  EXPECT_EQ(runKerf("grains --count many --out '" + out.string() + "'").code, 2);
  EXPECT_FALSE(std::filesystem::exists(out / "grains.csv"));
}

TEST(GrainsCommand, ACountThatCannotFitInMemoryIsRefusedUpFront) {
  // Regression: --count 10000000 (about 93 GB) ran into std::bad_alloc or the OOM
  // killer. It is refused before anything is allocated, naming the option.
  const auto out = workDir() / "huge";
  const Result r = runKerf("grains --count 10000000 --out '" + out.string() + "'");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--count 10000000"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(GrainsCommand, UnderAMemoryCapWhatIsAdmittedRunsToItsEnd) {
  // The estimate under-counted: under `ulimit -v 4000000` --count 390000 was admitted and
  // failed after 68 s with std::bad_alloc, leaving part of its output. Under a 200 MB cap,
  // 19000 grains (admitted at 10 kB a grain) are refused at once; 2000 run to their end.
  const auto out = workDir() / "capped";
  std::filesystem::remove_all(out);
  const Result big = ::kerf::testing::runKerfCli(
      "grains --count 19000 --out '" + out.string() + "'", "ulimit -v 200000;");
  EXPECT_EQ(big.code, 2) << big.err;
  EXPECT_NE(big.err.find("--count 19000: needs about"), std::string::npos) << big.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  const Result fits = ::kerf::testing::runKerfCli(
      "grains --count 2000 --out '" + out.string() + "'", "ulimit -v 200000;");
  ASSERT_EQ(fits.code, 0) << fits.err;
  EXPECT_EQ(nlohmann::json::parse(slurp(out / "summary.json"))["count"], 2000);
  EXPECT_EQ(readCsv(out / "grains.csv").size(), 2001u);  // the header and a row a grain
}

TEST(GrainsCommand, NeverExitsZeroWithoutItsFilesAndTakesOnlySeedsThatFit) {
  // Regression: summary.json was checked before its flush at close, so a full disk
  // gave exit 0 and a 0-byte file; --seed -1 and 2^64 silently became 2^64 - 1. Here
  // summary.json is a link to /dev/full (a full disk for the old in-place write): exit 0
  // must mean that the summary reads back (it is now written whole, then renamed).
  const auto out = workDir() / "full";
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(out);
  std::filesystem::create_symlink("/dev/full", out / "summary.json");
  const Result r = runKerf("grains --count 20 --out '" + out.string() + "'");
  if (r.code == 0) {
    const auto j = nlohmann::json::parse(slurp(out / "summary.json"));
    EXPECT_EQ(j["count"], 20);
  } else if (r.code == 2) {  // refused up front: a summary.json that is not its own output
    EXPECT_NE(r.err.find("did not write"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out / "grains.csv"));
  } else {
    EXPECT_EQ(r.code, 1) << r.err;
  }
  for (const char* seed : {"-1", "18446744073709551616", "9007199254740993", "1e3", "x"}) {
    const Result bad = runKerf(std::string("grains --count 5 --seed ") + seed + " --out '" +
                               (workDir() / "seed").string() + "'");
    EXPECT_EQ(bad.code, 2) << seed;
    EXPECT_NE(bad.err.find(std::string("--seed ") + seed), std::string::npos) << bad.err;
  }
  // The largest seed is taken as it is.
  const auto big = workDir() / "big-seed";
  ASSERT_EQ(runKerf("grains --count 5 --seed 9007199254740992 --out '" + big.string() + "'").code,
            0);
  EXPECT_EQ(nlohmann::json::parse(slurp(big / "summary.json"))["seed"].get<std::uint64_t>(),
            9007199254740992ull);
}
