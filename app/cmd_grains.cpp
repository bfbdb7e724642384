// `kerf grains`: generate a sample of abrasive grains (MODEL.md 5) and write their
// table, their shapes for ParaView and a size summary against the FEPA limits.
#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "command.hpp"
#include "kerf/config/config_toml.hpp"
#include "kerf/geom/grains.hpp"
#include "kerf/output/run_files.hpp"
#include "kerf/output/table.hpp"
#include "kerf/output/vtk.hpp"
#include "kerf/platform/output_dir.hpp"
#include "run_common.hpp"

namespace kerf::app {
namespace {

struct GrainsOptions {
  std::string grit = "F800";
  std::string shape = "normal";
  int count = 1000;
  std::string seed = "1";  // text: checked here (CLI11 wrapped -1 and 2^64 to 2^64 - 1)
  std::string out = "kerf-grains";
};

// As grains.seed (config/keys.cpp): exact as a double and as a TOML integer.
constexpr std::uint64_t kMaxSeed = std::uint64_t{1} << 53;

std::uint64_t parseSeed(const std::string& text) {
  std::uint64_t v = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || ec != std::errc{} || ptr != end || v > kMaxSeed)
    throw BadInput(fmt::format("--seed {}: must be an integer from 0 to {}", text, kMaxSeed));
  return v;
}

// As grains.count's upper bound (config/keys.cpp): 10^7 grains needed about 93 GB.
constexpr int kMaxCount = 1'000'000;

std::string allowedGrits() {
  std::string s;
  for (const auto& g : geom::knownGrits()) s += (s.empty() ? "" : ", ") + g.name;
  return s;
}

// Sample quantile with linear interpolation between order statistics (q in [0, 1]).
double quantile(const std::vector<double>& sorted, double q) {
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(pos));
  const std::size_t j = std::min(i + 1, sorted.size() - 1);
  return sorted[i] + (pos - static_cast<double>(i)) * (sorted[j] - sorted[i]);
}

/// The grit of --grit, spelt exactly as grains.grit must be (the config refuses "f800":
/// `kerf grains` said yes to what a run then refused).
const geom::GritSpec& checkedGrit(const std::string& name) {
  const auto& names = config::allowedGrits();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    std::string hint;
    if (const std::string near = config::closestName(name, names); !near.empty())
      hint = fmt::format(" (did you mean '{}'?)", near);
    throw BadInput(
        fmt::format("--grit '{}': unknown grit{}; allowed: {}", name, hint, allowedGrits()));
  }
  return *geom::findGrit(name);
}

/// Count and memory of --count (as grains.count, output::checkRunMemory).
void checkCount(int count) {
  if (count <= 0 || count > kMaxCount)
    throw BadInput(fmt::format("--count {}: must be an integer from 1 to {}", count, kMaxCount));
  // Grains, their table and their VTK polygons in memory, on top of what kerf holds already.
  if (const double need = count * output::kBytesPerSampledGrain,
      have = output::memoryBudgetBytes() - output::memoryInUseBytes();
      need > have)
    throw BadInput(fmt::format(
        "--count {}: needs about {:.3g} GB of memory, more than the {:.3g} GB this machine allows",
        count, need / 1e9, have / 1e9));
}

// The options checked before anything is drawn (exit 2 with the option, value and range).
const geom::GritSpec& checkOptions(const GrainsOptions& o) {
  const geom::GritSpec& grit = checkedGrit(o.grit);
  const auto& shapes = config::allowedShapes();
  if (!geom::parseShapeMode(o.shape) ||
      std::find(shapes.begin(), shapes.end(), o.shape) == shapes.end())
    throw BadInput(fmt::format(
        "--shape '{}': unknown shape; allowed: normal, prolate, oblate, mixture", o.shape));
  checkCount(o.count);
  if (const std::string problem = platform::outputDirectoryProblem(o.out); !problem.empty())
    throw BadInput(fmt::format("--out '{}': {}; nothing was written", o.out, problem));
  return grit;
}

constexpr double kUm = 1e6;

// grains.csv: one row a grain, lengths in um, 6 significant digits (a table for people).
void writeTable(const std::vector<geom::Grain>& grains, const std::filesystem::path& file) {
  auto csv = output::CsvWriter::inMemory({"id", "shape", "d_eq_um", "volume_um3", "circumradius_um",
                                          "faces", "vertices", "aspect_ratio"},
                                         file);
  auto six = [](double v) { return output::CsvValue::rounded(v, 6); };
  for (std::size_t i = 0; i < grains.size(); ++i) {
    const auto& g = grains[i];
    csv.writeRow({i, geom::shapeClassName(g.shapeClass), six(g.dEq * kUm),
                  six(g.shape.volume() * kUm * kUm * kUm), six(g.shape.circumradius() * kUm),
                  g.shape.faces().size(), g.shape.vertices().size(),
                  six(geom::aspectRatio(g.shape))});
  }
  platform::writeFileAtomic(file, csv.text());  // checked to the last byte
}

// grains.vtp: the shapes on a cubic grid, principal axes along x, y, z, in um.
void writeShapes(const std::vector<geom::Grain>& grains, const std::filesystem::path& file) {
  double rMax = 0.0;
  for (const auto& g : grains) rMax = std::max(rMax, g.shape.circumradius());
  output::PolyDataBuilder vtp;
  const int count = static_cast<int>(grains.size());
  const int side = static_cast<int>(std::ceil(std::cbrt(static_cast<double>(count)) - 1e-9));
  const double spacing = 2.2 * rMax;
  for (int i = 0; i < count; ++i) {
    Pose pose;
    pose.position = spacing * Vec3(i % side, (i / side) % side, i / (side * side));
    const int n = vtp.addPolyhedron(grains[i].shape, pose, kUm);
    vtp.addCellScalar("id", i, n);
    vtp.addCellScalar("d_eq_um", grains[i].dEq * kUm, n);
    vtp.addCellScalar("shape", static_cast<double>(grains[i].shapeClass), n);
  }
  vtp.write(file);
}

// summary.json and the line printed. FEPA's ds3 is the size that 3 % of the grains exceed
// (the 97 % quantile of d), ds94 the size that 94 % exceed (the 6 % quantile).
void writeSummary(const GrainsOptions& o, const geom::GritSpec& grit, std::uint64_t seed,
                  const geom::GritDistribution& sizes, const std::vector<geom::Grain>& grains,
                  const std::filesystem::path& dir) {
  std::vector<double> d;
  double arSum = 0.0;
  int classCount[3] = {0, 0, 0};
  for (const auto& g : grains) {
    d.push_back(g.dEq * kUm);
    arSum += geom::aspectRatio(g.shape);
    ++classCount[static_cast<int>(g.shapeClass)];
  }
  std::sort(d.begin(), d.end());
  nlohmann::json j;
  j["count"] = o.count;
  j["grit"] = grit.name;
  j["shape"] = o.shape;
  j["seed"] = seed;
  j["d_eq_um_ds3"] = quantile(d, 0.97);
  j["d_eq_um_ds50"] = quantile(d, 0.50);
  j["d_eq_um_ds94"] = quantile(d, 0.06);
  j["d_eq_um_min"] = d.front();
  j["d_eq_um_max"] = d.back();
  j["quantile_note"] =
      "ds3 = size exceeded by 3 % of grains (97th percentile of d_eq), ds50 = median, "
      "ds94 = size exceeded by 94 % (6th percentile); d_eq = volume-equivalent diameter";
  j["fepa_limits_um"] = {
      {"ds3_max", grit.ds3_max_um}, {"ds50", grit.ds50_um}, {"ds94_min", grit.ds94_min_um}};
  j["sigma_ln"] = sizes.sigmaLn();
  j["mean_aspect_ratio"] = arSum / o.count;
  j["shape_counts"] = {
      {"normal", classCount[0]}, {"prolate", classCount[1]}, {"oblate", classCount[2]}};
  platform::writeFileAtomic(dir / "summary.json", j.dump(2) + "\n");
  fmt::print(
      "kerf grains: {} {} grains ({}), seed {}: d_eq ds94/ds50/ds3 = {:.2f}/{:.2f}/{:.2f} um "
      "(FEPA {:g}/{:g}/{:g}), mean aspect ratio {:.2f} -> {}\n",
      o.count, o.shape, grit.name, seed, quantile(d, 0.06), quantile(d, 0.5), quantile(d, 0.97),
      grit.ds94_min_um, grit.ds50_um, grit.ds3_max_um, arSum / o.count, dir.string());
}

/// `kerf grains` writes into an empty directory or over its own earlier output only (never
/// over a run's summary.json): the directory's entries are checked under its lock.
void checkGrainsDirectory(const std::filesystem::path& dir) {
  static const std::vector<std::string> kOwn{output::kLockFile, "grains.csv", "grains.vtp",
                                             "summary.json"};
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    bool own = std::find(kOwn.begin(), kOwn.end(), name) != kOwn.end();
    if (own && name == "summary.json") {
      try {  // a grains summary (a file of a few kB) has the FEPA limits; a run's has none
        own =
            !e.is_symlink() &&
            nlohmann::json::parse(platform::readFile(e.path(), 1 << 20)).contains("fepa_limits_um");
      } catch (const std::exception&) {
        own = false;
      }
    }
    if (!own)
      throw BadInput(fmt::format(
          "--out '{}' holds {}, which `kerf grains` did not write: it writes only into an empty "
          "directory or over its own output (grains.csv, grains.vtp, summary.json); nothing was "
          "written",
          dir.string(), name));
  }
}

int grainsCommand(const GrainsOptions& o) {
  const geom::GritSpec& grit = checkOptions(o);
  const auto mode = geom::parseShapeMode(o.shape);
  const std::uint64_t seed = parseSeed(o.seed);
  const std::filesystem::path dir(o.out);
  // An existing directory is taken (its lock) and checked before the grains are drawn.
  std::unique_ptr<output::RunDirectoryLock> lock;
  std::error_code ec;
  if (std::filesystem::is_directory(dir, ec)) {
    lock = lockRunDirectory(dir);
    checkGrainsDirectory(dir);
  }
  const geom::GritDistribution sizes(grit);
  const geom::ShapeParams params;
  geom::Rng rng(seed);
  std::vector<geom::Grain> grains;
  grains.reserve(static_cast<std::size_t>(o.count));
  for (int i = 0; i < o.count; ++i) grains.push_back(geom::drawGrain(*mode, sizes, params, rng));

  if (!lock) {
    std::filesystem::create_directories(dir, ec);
    if (ec)
      throw BadInput(
          fmt::format("--out '{}': cannot create the directory: {}", dir.string(), ec.message()));
    lock = lockRunDirectory(dir);
    checkGrainsDirectory(dir);
  }
  writeTable(grains, dir / "grains.csv");
  writeShapes(grains, dir / "grains.vtp");
  writeSummary(o, grit, seed, sizes, grains, dir);
  return kOk;
}

void setupGrains(CLI::App& root, int* code) {
  auto o = std::make_shared<GrainsOptions>();
  CLI::App* cmd = root.add_subcommand(
      "grains",
      "Generate abrasive grains (random cuts of a cube / 2x1x1 / 2x2x1 body, FEPA sizes) and "
      "write DIR/grains.csv, DIR/grains.vtp (ParaView) and DIR/summary.json");
  cmd->add_option("--grit", o->grit, "FEPA micrograin grit: " + allowedGrits())
      ->capture_default_str();
  cmd->add_option("--shape", o->shape, "grain shape: normal, prolate, oblate, mixture")
      ->capture_default_str();
  cmd->add_option("--count", o->count, "number of grains")->capture_default_str();
  cmd->add_option("--seed", o->seed, "random seed (same seed, same grains)")->capture_default_str();
  cmd->add_option("--out", o->out, "output directory (created if missing)")
      ->type_name("DIR")
      ->capture_default_str();
  cmd->callback([o, code] { *code = grainsCommand(*o); });
}

}  // namespace

KERF_REGISTER_COMMAND(10, setupGrains);

}  // namespace kerf::app
