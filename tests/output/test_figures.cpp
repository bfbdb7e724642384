// Paper-style figures (src/kerf/output/figures.hpp) from a synthetic run directory written
// in exactly the format of the process code (docs/USER-GUIDE.md's file list).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>

#include "common/temp_dir.hpp"
#include "kerf/output/figures.hpp"
#include "kerf/output/table.hpp"
#include "kerf/platform/python_interpreter.hpp"

namespace fs = std::filesystem;
using namespace kerf;
using namespace kerf::output;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kSteps = 60;
constexpr int kFlank = 8, kFront = 25, kPartitions = 2 * kFlank + kFront;
constexpr double kWireDiameter_um = 140.0;
// Sine fit of the synthetic partition rates (um/s): r = a sin(t) + b cos(t) + c.
constexpr double kA = 0.9, kB = 0.05, kC = 0.05;

// Kerf half-width (= front radius) after `step` steps: grows from R0 = 98 um (d_w/2 +
// 22 um gap, MODEL.md 7) towards 104 um, like the paper's Fig. 6.
double halfWidth_um(int step) {
  return 98.0 + 6.0 * (1.0 - std::exp(-step / 12.0));
}

// The profile of MODEL.md 7: left flank up from one radius below the wire centre, the
// semicircular front over the top, the right flank down (42 vertices, 41 partitions).
std::vector<std::pair<double, double>> profile(double r) {
  std::vector<std::pair<double, double>> v;
  for (int k = 0; k <= kFlank; ++k) v.emplace_back(-r, -r + r * k / kFlank);
  for (int k = 1; k <= kFront; ++k) {
    const double t = kPi - kPi * k / kFront;
    v.emplace_back(r * std::cos(t), r * std::sin(t));
  }
  for (int k = 1; k <= kFlank; ++k) v.emplace_back(r, -r * k / kFlank);
  return v;
}

// Grains in the gap between the wire and the profile (upper half, where they gather).
void writeGrains(const fs::path& file, double wireX, double wireY, double r, std::mt19937& rng) {
  CsvWriter w(file, {"id", "x_um", "y_um", "z_um", "d_eq_um", "shape"});
  std::lognormal_distribution<double> size(std::log(6.5), 0.25);  // F800-like d_eq
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int id = 0;
  for (int tries = 0; id < 300 && tries < 100000; ++tries) {
    const double d = size(rng);
    const double t = kPi * (-0.1 + 1.2 * u(rng));
    const double rho = 0.5 * kWireDiameter_um + 0.5 * d + u(rng) * 40.0;
    const double x = wireX + rho * std::cos(t), y = wireY + rho * std::sin(t);
    if (std::hypot(x, y) > r - 0.5 * d || y < -r) continue;  // inside the kerf only
    w.writeRow({id++, x, y, 1000.0 * u(rng), d, "normal"});
  }
}

void writeRunDirectory(const fs::path& dir) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::exponential_distribution<double> forceDist(1.0 / 1.2);  // mN, mean 1.2 mN

  CsvWriter steps(dir / "steps.csv",
                  {"step", "time_s", "kerf_width_um", "crack_width_um", "max_rate_um_s", "scale",
                   "feed_um", "wire_x_um", "wire_y_um", "grains_in_zone", "grains_lost", "events",
                   "contacts", "moved", "dem_steps", "wall_s"});
  CsvWriter parts(dir / "partitions.csv", {"step", "partition", "angle_deg", "rate_um_s",
                                           "depth_um", "events", "max_force_mN", "crack_depth_um"});
  CsvWriter prof(dir / "profile.csv", {"step", "vertex", "x_um", "y_um"});
  CsvWriter forces(dir / "forces.csv", {"time_s", "grain", "partition", "force_mN"});
  auto writeProfile = [&](int step) {
    const auto v = profile(halfWidth_um(step));
    for (std::size_t k = 0; k < v.size(); ++k) prof.writeRow({step, k, v[k].first, v[k].second});
  };
  writeProfile(0);
  const double period_s = 25e-6;
  for (int s = 1; s <= kSteps; ++s) {
    const double r = halfWidth_um(s);
    const double crack = 2.0 * r + 9.0 + 0.6 * noise(rng);
    steps.writeRow({s, s * period_s, 2.0 * r, crack, 1.0 + 0.05 * noise(rng), 2.1, 2.0 * s, 0.4,
                    15.0 + 5.0 * (1.0 - std::exp(-s / 12.0)), 300, s / 20, 40 + s % 7, 520, 1, 2500,
                    0.8});
    for (int p = 1; p <= kPartitions; ++p) {
      // angle_deg as the process writes it (saw::IngotProfile::angle): the direction of
      // the segment's normal into the ingot, 180 on the left flank, 0 on the right one,
      // the polar angle of the segment's centre on the front.
      const auto v = profile(r);
      const double cx = 0.5 * (v[p - 1].first + v[p].first);
      const double cy = 0.5 * (v[p - 1].second + v[p].second);
      const double angle = p <= kFlank           ? 180.0
                           : p > kFlank + kFront ? 0.0
                                                 : std::atan2(cy, cx) * 180.0 / kPi;
      const bool front = p > kFlank && p <= kFlank + kFront;
      const double t = angle * kPi / 180.0;
      const double rate =
          front ? kA * std::sin(t) + kB * std::cos(t) + kC + 0.08 * noise(rng) : 0.02;
      parts.writeRow({s, p, angle, rate, rate * period_s * 1e3, front ? 3 : 0,
                      front ? 3.0 + std::abs(noise(rng)) : 0.5, front ? 4.0 : 0.0});
    }
    for (int k = 0; k < 50; ++k) {
      forces.writeRow(
          {(s - 1 + k / 50.0) * period_s, k % 300, kFlank + 1 + k % kFront, forceDist(rng)});
    }
    writeProfile(s);
  }
  writeGrains(dir / "grains_start.csv", 0.0, 0.0, halfWidth_um(0), rng);
  writeGrains(dir / "grains_end.csv", 0.6, 20.0, halfWidth_um(kSteps), rng);
  nlohmann::json summary = {{"window_steps", 30},
                            {"sine_fit", {{"a_um_s", kA}, {"b_um_s", kB}, {"c_um_s", kC}}},
                            {"wire_diameter_um", kWireDiameter_um},
                            {"wire_centre_end_um", {0.6, 20.0}},
                            {"sawing_rate_um_s", std::hypot(kA, kB) + kC},
                            {"kerf_width_um", 2.0 * halfWidth_um(kSteps)},
                            {"converged", true}};
  platform::writeFileAtomic(dir / "summary.json", summary.dump(2));
}

// PNG signature and the IHDR chunk's width and height (big-endian, bytes 16-23).
struct PngInfo {
  bool signature = false;
  std::uint32_t width = 0, height = 0;
};
PngInfo pngInfo(const fs::path& file) {
  const std::string b = platform::readFile(file);
  PngInfo info;
  if (b.size() < 24) return info;
  info.signature = b.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0 && b.compare(12, 4, "IHDR") == 0;
  auto be32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(b[at + i]);
    return v;
  };
  info.width = be32(16);
  info.height = be32(20);
  return info;
}

class FiguresTest : public ::kerf::testing::TempDirTest {
 protected:
  // Keep the figures of a failed test (or with KERF_KEEP_FIGURES set) to look at.
  FiguresTest() : TempDirTest("figures", true) {}
  void TearDown() override {
    if (!std::getenv("KERF_KEEP_FIGURES")) TempDirTest::TearDown();
  }
};

}  // namespace

TEST_F(FiguresTest, AllFourFiguresAreWrittenAsPngs) {
  writeRunDirectory(dir_);
  makeFigures(dir_);
  // Sizes follow from the script's figsize (inches) x 150 dpi: the cross-section is
  // 11 x 6.2 in, the others 8 x 5 in. Anything else means the figure was not drawn as
  // designed (e.g. a bbox crop cut it, or a blank default figure was saved).
  const std::uint32_t expected[4][2] = {{1650, 930}, {1200, 750}, {1200, 750}, {1200, 750}};
  for (std::size_t i = 0; i < kFigureFiles.size(); ++i) {
    const fs::path png = dir_ / "figures" / std::string(kFigureFiles[i]);
    ASSERT_TRUE(fs::exists(png)) << png;
    const PngInfo info = pngInfo(png);
    EXPECT_TRUE(info.signature) << png;
    EXPECT_GT(info.width, 300u) << png;
    EXPECT_GT(info.height, 300u) << png;
    EXPECT_EQ(info.width, expected[i][0]) << png;
    EXPECT_EQ(info.height, expected[i][1]) << png;
  }
  // The cross-section really shows the ingot and the grains: decode it and count pixels
  // of the ingot grey (#c9ced6) and the grain fill (#d9a441 at 85 % opacity on white or
  // grey, so matched loosely). An empty axes would have neither.
  const std::string py = platform::findPython({"matplotlib", "numpy"});
  const platform::ProcessResult r =
      platform::runProcess({py, "-c",
                            "import sys, numpy as np, matplotlib.image as im\n"
                            "a = (im.imread(sys.argv[1])[..., :3] * 255).astype(int)\n"
                            "ingot = np.all(np.abs(a - [0xc9, 0xce, 0xd6]) <= 2, axis=-1).mean()\n"
                            "grain = (np.abs(a - [0xd9, 0xa4, 0x41]).max(axis=-1) <= 30).sum()\n"
                            "print(ingot, grain)\n",
                            (dir_ / "figures" / std::string(kFigureFiles[0])).string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  double ingotFraction = 0.0, grainPixels = 0.0;
  ASSERT_EQ(std::sscanf(r.out.c_str(), "%lf %lf", &ingotFraction, &grainPixels), 2) << r.out;
  // The ingot band fills roughly a third of each panel (the panels are ~70 % of the
  // image): more than 10 % of the image is grey unless the shading is missing.
  EXPECT_GT(ingotFraction, 0.10);
  // 2 x 300 grains of ~6.5 um at ~3.7 px/um are ~ 600 discs of ~ 450 px: well above 10^4.
  EXPECT_GT(grainPixels, 1e4);
}

TEST_F(FiguresTest, MissingFileFailsWithPythonsMessage) {
  writeRunDirectory(dir_);
  fs::remove(dir_ / "partitions.csv");
  try {
    makeFigures(dir_);
    FAIL() << "no error for a missing partitions.csv";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("partitions.csv"), std::string::npos) << e.what();
  }
}

TEST(FigureScript, IsTheSourceFileEmbeddedAtBuildTime) {
  // The binary carries src/kerf/output/python/run_figures.py (no file is looked up at run time);
  // the build regenerates the embedded copy whenever the file changes.
  EXPECT_EQ(std::string(figureScript()),
            platform::readFile(fs::path(KERF_SOURCE_DIR) / "src" / "kerf" / "output" / "python" /
                               "run_figures.py"));
}
