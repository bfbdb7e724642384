// `kerf report`: a run's post-processing recomputed from the files of its directory.
#include <fmt/format.h>

#include <map>
#include <stdexcept>

#include "kerf/config/config_toml.hpp"
#include "kerf/output/run_files.hpp"
#include "kerf/output/units.hpp"
#include "kerf/saw/params.hpp"

namespace kerf::output {
namespace fs = std::filesystem;
using namespace units;

namespace {

// The tables must be whole and consistent, and no shorter than the summary they would
// replace (a cut file must not overwrite a good summary.json).
void checkReportable(const fs::path& dir, const Config& config) {
  const std::size_t rows = wholeLines(dir / "steps.csv").rowCount();
  if (rows == 0)
    throw CsvError((dir / "steps.csv").string() + ": no steps (header only); nothing to report");
  // The other tables going on past steps.csv's last step: steps.csv is the one cut.
  for (const char* other : {"partitions.csv", "profile.csv"}) {
    const CsvReader t = wholeLines(dir / other);
    if (t.rowCount() == 0 || !t.hasColumn("step")) continue;
    const double last = t.number(t.rowCount() - 1, "step");
    if (last > static_cast<double>(rows))
      throw CsvError(fmt::format(
          "{}: {} steps, but {} goes on to step {}: steps.csv is cut; summary.json is left as "
          "it is",
          (dir / "steps.csv").string(), rows, other, last));
  }
  checkRunTables(dir, config, static_cast<int>(rows), false);
  if (!fs::exists(dir / "summary.json")) return;
  int had = 0;
  try {
    had = nlohmann::json::parse(platform::readFile(dir / "summary.json")).value("steps", 0);
  } catch (const std::exception&) {  // an unreadable summary is what a report replaces
  }
  if (had > static_cast<int>(rows))
    throw CsvError(fmt::format(
        "{}: {} steps, but summary.json reports {}: the tables are cut; summary.json is left "
        "as it is",
        (dir / "steps.csv").string(), rows, had));
}

std::vector<saw::StepRecord> readSteps(const CsvReader& steps) {
  std::vector<saw::StepRecord> rec(steps.rowCount());
  for (std::size_t i = 0; i < rec.size(); ++i) {
    saw::StepRecord& s = rec[i];
    s.step = static_cast<int>(steps.number(i, "step"));
    s.time = steps.number(i, "time_s");
    s.kerfWidth = steps.number(i, "kerf_width_um") / kToUm;
    s.crackWidth = steps.number(i, "crack_width_um") / kToUm;
    s.feed = steps.number(i, "feed_um") / kToUm;
    s.grainsLost = static_cast<int>(steps.number(i, "grains_lost"));
    s.maxRate = steps.number(i, "max_rate_um_s") / kToUm;
    s.scale = steps.number(i, "scale");
    s.events = static_cast<int>(steps.number(i, "events"));
    s.moved = steps.number(i, "moved") != 0.0;  // the stop rule counts the steps that moved
    s.wireX = steps.number(i, "wire_x_um") / kToUm;
    s.wireY = steps.number(i, "wire_y_um") / kToUm;
    if (steps.hasColumn("wire_gap_um")) s.wireGap = steps.number(i, "wire_gap_um") / kToUm;
    if (steps.hasColumn("removed_volume_um3"))
      s.removedVolume = steps.number(i, "removed_volume_um3") / kToUm3;
    if (steps.hasColumn("wire_load_share")) s.wireLoadShare = steps.number(i, "wire_load_share");
    if (steps.hasColumn("grain_impulse_N_s")) s.grainImpulse = steps.number(i, "grain_impulse_N_s");
    if (steps.hasColumn("wire_removed_volume_um3"))
      s.wireRemovedVolume = steps.number(i, "wire_removed_volume_um3") / kToUm3;
  }
  return rec;
}

std::vector<std::vector<saw::PartitionRecord>> readPartitions(const CsvReader& parts,
                                                              std::size_t steps, int np) {
  std::vector<std::vector<saw::PartitionRecord>> p(steps, std::vector<saw::PartitionRecord>(np));
  for (std::size_t i = 0; i < parts.rowCount(); ++i) {
    const int s = static_cast<int>(parts.number(i, "step")) - 1;
    const int k = static_cast<int>(parts.number(i, "partition")) - 1;
    if (s < 0 || s >= static_cast<int>(steps) || k < 0 || k >= np) continue;
    p[s][k].rate = parts.number(i, "rate_um_s") / kToUm;
    p[s][k].depth = parts.number(i, "depth_um") / kToUm;
    p[s][k].events = static_cast<int>(parts.number(i, "events"));
    p[s][k].maxForce = parts.number(i, "max_force_mN") / kToMN;
    p[s][k].crackDepth = parts.number(i, "crack_depth_um") / kToUm;
  }
  return p;
}

// The profile of every step (profile.csv: one block per step, wire re-centred at y = 0).
using Profiles = std::map<int, std::vector<Vec2>>;
Profiles readProfiles(const CsvReader& prof) {
  Profiles blocks;
  for (std::size_t i = 0; i < prof.rowCount(); ++i)
    blocks[static_cast<int>(prof.number(i, "step"))].emplace_back(prof.number(i, "x_um") / kToUm,
                                                                  prof.number(i, "y_um") / kToUm);
  return blocks;
}

// Columns a run written before kerf had them lacks: the same values, from the other files.
void fillOlderColumns(const fs::path& dir, const Config& config, const CsvReader& steps,
                      const Profiles& blocks, std::vector<saw::StepRecord>& rec) {
  const int ff = config.ingot.flank_partitions, fl = ff + config.ingot.front_partitions - 1;
  if (!steps.hasColumn("wire_gap_um")) {
    // The same distance, from the stored profiles.
    const double rw = 0.5 * config.wire.diameter_um / kToUm;
    for (saw::StepRecord& s : rec)
      if (auto b = blocks.find(s.step); b != blocks.end() && b->second.size() >= 2)
        s.wireGap = saw::IngotProfile(b->second, ff, fl).distanceTo(Vec2(s.wireX, 0.0)) - rw;
  }
  if (!steps.hasColumn("removed_volume_um3") && fs::exists(dir / "events.csv")) {
    // The same sums, from the events' forces.
    const saw::RemovalModel removal(saw::removalParams(config.removal));
    const CsvReader ev(dir / "events.csv");
    for (std::size_t i = 0; i < ev.rowCount(); ++i) {
      const int s = static_cast<int>(ev.number(i, "step")) - 1;
      if (s >= 0 && s < static_cast<int>(rec.size()))
        rec[s].removedVolume += removal.removedVolume(ev.number(i, "max_force_mN") / kToMN);
    }
  }
}

// The layout's own profile with the last step's stored vertices: the radial directions of
// the update (and so the crack width) are then exactly the run's.
saw::IngotProfile finalProfile(const fs::path& dir, const Config& config, const Profiles& blocks,
                               int last) {
  const auto it = blocks.find(last);
  const std::vector<Vec2> verts = it != blocks.end() ? it->second : std::vector<Vec2>{};
  saw::IngotProfile profile = saw::IngotProfile::initialKerf(
      Vec2::Zero(), 0.5 * config.wire.diameter_um / kToUm, config.ingot.initial_gap_um / kToUm,
      config.ingot.flank_partitions, config.ingot.front_partitions,
      config.ingot.side_gap_ratio * config.ingot.initial_gap_um / kToUm);
  if (verts.size() != profile.vertices().size())
    throw std::runtime_error(fmt::format(
        "{}: the last step's profile has {} vertices, but the config's layout has {} "
        "(ingot.flank_partitions, ingot.front_partitions): the files do not belong together",
        (dir / "profile.csv").string(), verts.size(), profile.vertices().size()));
  profile.setVertices(verts);
  return profile;
}

// The SiC grains' long axes and shape classes at the end (grains_end.csv, which a finished
// run has: without it the orientation statistics would read as zero grains).
void readGrainAxes(const fs::path& dir, std::vector<Vec3>& axes,
                   std::vector<std::uint8_t>& classes) {
  std::error_code ec;
  if (!fs::is_regular_file(dir / "grains_end.csv", ec))
    throw CsvError(fmt::format(
        "{}: missing; the orientation statistics come from it; summary.json is left as it is",
        (dir / "grains_end.csv").string()));
  const CsvReader g(dir / "grains_end.csv");
  for (std::size_t i = 0; i < g.rowCount(); ++i) {
    if (g.text(i, "material") != "SiC") continue;
    axes.emplace_back(g.number(i, "axis_x"), g.number(i, "axis_y"), g.number(i, "axis_z"));
    const std::string& sh = g.text(i, "shape");
    classes.push_back(sh == "prolate" ? 1 : sh == "oblate" ? 2 : 0);
  }
}

// The summary from the recomputed results, with what only the run's own summary knows:
// its wall time, the wire's end position and the facts of the set-up.
nlohmann::json reportedSummary(const fs::path& dir, const ReportedRun& run,
                               const std::vector<saw::StepRecord>& rec) {
  const fs::path file = dir / "summary.json";
  nlohmann::json old;
  double wall = 0.0;
  Vec3 wireEnd = Vec3::Zero();
  std::error_code ec;
  if (fs::exists(file, ec)) {
    const auto bad = [&](const std::string& what) {
      return std::runtime_error(fmt::format(
          "{}: {}; it is not the run's summary (remove it, and `kerf report` writes a new one "
          "without the run's wall time and set-up facts)",
          file.string(), what));
    };
    if (!fs::is_regular_file(file, ec)) throw bad("not a file");
    try {
      old = nlohmann::json::parse(platform::readFile(file));
      if (!old.is_object()) throw bad("not a JSON object");
      wall = old.value("wall_time_s", 0.0);
      if (old.contains("wire_centre_end_um"))
        wireEnd = Vec3(old.at("wire_centre_end_um").at(0).get<double>() / kToUm,
                       old.at("wire_centre_end_um").at(1).get<double>() / kToUm, 0.0);
    } catch (const nlohmann::json::exception& e) {
      const std::string what = e.what();  // "[json.exception.type_error.302] type must be ..."
      throw bad(what.substr(what.find("] ") == std::string::npos ? 0 : what.find("] ") + 2));
    }
  }
  nlohmann::json summary = summaryJson(run.config, run.results, rec, wall, nullptr, wireEnd);
  if (!old.is_null()) {
    for (const char* k :
         {"sic_grains", "debris_grains", "initial_volume_fraction", "inflow_volume_fraction",
          "time_step_s", "dem_steps_per_period", "lapping_force_N", "placement"})
      if (old.contains(k)) summary[k] = old[k];
  }
  return summary;
}

}  // namespace

ReportedRun reportRun(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw std::runtime_error("no run directory " + dir.string());
  ReportedRun out;
  out.config = config::loadConfig(dir / "config.toml");
  checkReportable(dir, out.config);
  const CsvReader steps(dir / "steps.csv");
  std::vector<saw::StepRecord> rec = readSteps(steps);
  const int np = out.config.ingot.flank_partitions * 2 + out.config.ingot.front_partitions;
  const auto p = readPartitions(CsvReader(dir / "partitions.csv"), rec.size(), np);
  const Profiles blocks = readProfiles(CsvReader(dir / "profile.csv"));
  fillOlderColumns(dir, out.config, steps, blocks, rec);
  const saw::IngotProfile profile =
      finalProfile(dir, out.config, blocks, rec.empty() ? 0 : rec.back().step);
  std::vector<Vec3> axes;
  std::vector<std::uint8_t> classes;
  readGrainAxes(dir, axes, classes);
  const int lost = rec.empty() ? 0 : rec.back().grainsLost;
  out.results =
      saw::evaluateRun(saw::ProcessParams(out.config), rec, p, profile, axes, classes, lost);
  out.summary = reportedSummary(dir, out, rec);
  return out;
}

}  // namespace kerf::output
