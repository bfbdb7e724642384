#include "kerf/io/run_output.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <stdexcept>

#include "kerf/io/checkpoint.hpp"
#include "kerf/io/config.hpp"
#include "kerf/io/vtk.hpp"

namespace kerf::io {
namespace fs = std::filesystem;
namespace {
constexpr double kToUm = 1e6;
constexpr double kToMN = 1e3;
constexpr double kToUm3 = 1e18;  // m^3 -> um^3

std::string stepFile(const char* what, int step) {
  return fmt::format("{}_{:05d}.vtp", what, step);
}
}  // namespace

const std::vector<std::string>& stepsColumns() {
  static const std::vector<std::string> c{"step",
                                          "time_s",
                                          "kerf_width_um",
                                          "crack_width_um",
                                          "max_rate_um_s",
                                          "scale",
                                          "feed_um",
                                          "wire_x_um",
                                          "wire_y_um",
                                          "grains_in_zone",
                                          "grains_lost",
                                          "events",
                                          "contacts",
                                          "moved",
                                          "dem_steps",
                                          "wall_s",
                                          "wire_gap_um",
                                          "removed_volume_um3",
                                          "wire_load_share",
                                          "grain_impulse_N_s",
                                          "wire_removed_volume_um3"};
  return c;
}
const std::vector<std::string>& partitionsColumns() {
  static const std::vector<std::string> c{"step",         "partition",     "angle_deg",
                                          "rate_um_s",    "depth_um",      "events",
                                          "max_force_mN", "crack_depth_um"};
  return c;
}
const std::vector<std::string>& eventsColumns() {
  static const std::vector<std::string> c{"step",         "time_s",       "partition", "grain",
                                          "max_force_mN", "start_time_s", "end_time_s"};
  return c;
}
const std::vector<std::string>& profileColumns() {
  static const std::vector<std::string> c{"step", "vertex", "x_um", "y_um"};
  return c;
}
const std::vector<std::string>& grainsColumns() {
  static const std::vector<std::string> c{"id",    "x_um",     "y_um",   "z_um",   "d_eq_um",
                                          "shape", "material", "axis_x", "axis_y", "axis_z"};
  return c;
}
const std::vector<std::string>& forcesColumns() {
  static const std::vector<std::string> c{"time_s", "grain", "partition", "force_mN"};
  return c;
}

RunDirectoryLock::RunDirectoryLock(const fs::path& dir) {
  const fs::path file = dir / kLockFile;
  // O_CLOEXEC: the figure script and other children must not inherit (and keep) the lock.
  fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw std::runtime_error(
        fmt::format("cannot create the lock file {}: {}", file.string(), std::strerror(errno)));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    char buf[32] = {};
    const ssize_t n = ::pread(fd_, buf, sizeof buf - 1, 0);
    ::close(fd_);
    fd_ = -1;
    if (err != EWOULDBLOCK)
      throw std::runtime_error(
          fmt::format("cannot lock {}: {}", file.string(), std::strerror(err)));
    std::string pid = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
    while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
    throw RunDirectoryBusy(fmt::format(
        "'{}' is in use by another kerf process (pid {}, holding {}): two runs in one "
        "directory would write every row twice; wait for it to end, or stop it first",
        dir.string(), pid.empty() ? std::string("unknown") : pid, file.string()));
  }
  const std::string pid = fmt::format("{}\n", ::getpid());
  if (::ftruncate(fd_, 0) != 0 ||
      ::pwrite(fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    // The lock holds without the pid; a refused process then says "pid unknown".
  }
}

RunDirectoryLock::~RunDirectoryLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock
}

bool runDirectoryEmpty(const fs::path& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().filename() != kLockFile) return false;
  return true;
}

double memoryBudgetBytes() {
  double budget = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * ::sysconf(_SC_PAGESIZE);
  if (!(budget > 0.0)) budget = std::numeric_limits<double>::infinity();
  try {  // cgroup v2 (containers, batch jobs): "max" or a number of bytes
    std::string text = readFile("/sys/fs/cgroup/memory.max");
    double limit = 0.0;
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
    if (parseDouble(text, limit) && limit > 0.0) budget = std::min(budget, limit);
  } catch (const std::exception&) {
  }
  rlimit rl{};
  if (::getrlimit(RLIMIT_AS, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY)
    budget = std::min(budget, static_cast<double>(rl.rlim_cur));
  return budget;
}

void checkRunMemory(const Config& c, std::string_view source) {
  // Rough sizes of what grows with the keys, in bytes (the fixed part is a few MB).
  const double partitions = 2.0 * c.ingot.flank_partitions + c.ingot.front_partitions;
  const double debrisShare =
      c.grains.debris_volume_fraction / std::pow(c.grains.debris_d50_ratio, 3);  // by number
  struct Part {
    std::string keys;
    double bytes;
  };
  const std::vector<Part> parts{
      {"grains.count (with grains.debris_volume_fraction)",
       c.grains.count * (1.0 + debrisShare) * kBytesPerGrain},
      // A brick: its polyhedron, piece and contact lists (~2 kB).
      {"ingot.flank_partitions, ingot.front_partitions x ingot.elements_along_wire",
       partitions * c.ingot.elements_along_wire * 2e3},
      // Per step: a step record (~0.2 kB) and one record per partition (40 B) in memory.
      {"process.max_steps x partitions (ingot.flank_partitions, ingot.front_partitions)",
       c.process.max_steps * (200.0 + 40.0 * partitions)},
      {"output.force_samples", c.output.force_samples * 24.0},
      // The wire prism: vertices, faces and per-side caches (~0.5 kB a side).
      {"wire.sides", c.wire.sides * 500.0},
  };
  double total = 0.0;
  const Part* largest = &parts.front();
  for (const Part& p : parts) {
    total += p.bytes;
    if (p.bytes > largest->bytes) largest = &p;
  }
  const double budget = memoryBudgetBytes();
  if (total <= budget) return;
  throw ConfigError(fmt::format(
      "{}: this run needs about {:.3g} GB of memory, more than the {:.3g} GB this machine allows "
      "(physical memory, cgroup and ulimit); the largest part, {:.3g} GB, comes from {}: lower "
      "them",
      source, total / 1e9, budget / 1e9, largest->bytes / 1e9, largest->keys));
}

namespace {
/// A run's table as far as whole lines go (a crash mid-row leaves a cut last line).
CsvReader wholeLines(const fs::path& file) {
  std::string text;
  try {
    text = readFile(file);
  } catch (const std::runtime_error& e) {
    throw CsvError(e.what());
  }
  text.resize(text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1);
  return CsvReader::fromString(text, file.string());
}
}  // namespace

void checkRunTables(const fs::path& dir, const Config& config, int steps, bool laterRows) {
  const int np = 2 * config.ingot.flank_partitions + config.ingot.front_partitions;
  const std::size_t n = static_cast<std::size_t>(steps);
  auto fail = [&](const fs::path& file, const std::string& what) {
    throw CsvError(fmt::format(
        "{}: {}; the run's files are cut or do not belong together (nothing was changed)",
        file.string(), what));
  };
  // Rows per step 0..n; each table's rows come in step order, rows after step n only
  // where `laterRows` (written after the last checkpoint). Every number finite.
  auto perStep = [&](const char* name, const std::vector<std::string>& numeric) {
    const fs::path file = dir / name;
    const CsvReader t = wholeLines(file);
    std::vector<std::size_t> count(n + 1, 0);
    const std::vector<double> step = t.numbers("step");
    double last = 0.0;
    for (std::size_t i = 0; i < step.size(); ++i) {
      const double s = step[i];
      if (!(s >= last) || s != std::floor(s))
        fail(file, fmt::format("row {} has step {} after step {}", i + 1, t.text(i, "step"), last));
      last = s;
      if (s > steps) {
        if (!laterRows) fail(file, fmt::format("row {} is of step {}, after the last step {}", i + 1, s, steps));
        break;
      }
      ++count[static_cast<std::size_t>(s)];
      for (const auto& col : numeric)
        if (!std::isfinite(t.number(i, col)))
          fail(file, fmt::format("row {}: {} = {} is not a finite number", i + 1, col, t.text(i, col)));
    }
    return count;
  };
  const auto stepRows = perStep("steps.csv", {"time_s", "kerf_width_um", "crack_width_um", "feed_um"});
  for (std::size_t s = 1; s <= n; ++s)
    if (stepRows[s] != 1)
      fail(dir / "steps.csv", fmt::format("{} rows of step {} (one per step expected, steps 1 to {})",
                                          stepRows[s], s, n));
  const auto partRows = perStep("partitions.csv", {"rate_um_s", "depth_um", "crack_depth_um"});
  for (std::size_t s = 1; s <= n; ++s)
    if (partRows[s] != static_cast<std::size_t>(np))
      fail(dir / "partitions.csv",
           fmt::format("{} rows of step {}, expected {} (one per partition)", partRows[s], s, np));
  const auto profRows = perStep("profile.csv", {"x_um", "y_um"});
  for (std::size_t s = 0; s <= n; ++s)
    if (profRows[s] != static_cast<std::size_t>(np + 1))
      fail(dir / "profile.csv",
           fmt::format("{} vertices at step {}, expected {}", profRows[s], s, np + 1));
  if (fs::exists(dir / "events.csv")) {
    const CsvReader st = wholeLines(dir / "steps.csv");
    const auto eventRows = perStep("events.csv", {"max_force_mN"});
    for (std::size_t i = 0; i < st.rowCount() && i < n; ++i)
      if (static_cast<double>(eventRows[i + 1]) != st.number(i, "events"))
        fail(dir / "events.csv", fmt::format("{} events of step {}, steps.csv says {}",
                                             eventRows[i + 1], i + 1, st.text(i, "events")));
  }
}

RunOutput::RunOutput(fs::path dir, const Config& config, int resumeStep)
    : dir_(std::move(dir)), config_(config) {
  // Before anything is cut back to the checkpoint: the rows up to it must all be there.
  if (resumeStep >= 0) checkRunTables(dir_, config_, resumeStep, true);
  fs::create_directories(dir_ / "vtk");
  fs::create_directories(dir_ / "figures");
  auto open = [&](const char* name, const std::vector<std::string>& cols) {
    if (resumeStep < 0) return std::make_unique<CsvWriter>(dir_ / name, cols);
    return std::make_unique<CsvWriter>(
        CsvWriter::resumeUpTo(dir_ / name, cols, "step", static_cast<double>(resumeStep)));
  };
  steps_ = open("steps.csv", stepsColumns());
  partitions_ = open("partitions.csv", partitionsColumns());
  events_ = open("events.csv", eventsColumns());
  profile_ = open("profile.csv", profileColumns());
  if (resumeStep >= 0) {
    // Re-list the VTK files written up to the checkpoint.
    for (int s = 0; s <= resumeStep; ++s) {
      if (!fs::exists(dir_ / "vtk" / stepFile("grains", s))) continue;
      const double t = s * config_.process.period_us * 1e-6;
      vtkGrains_.emplace_back(t, stepFile("grains", s));
      vtkWire_.emplace_back(t, stepFile("wire", s));
      vtkIngot_.emplace_back(t, stepFile("ingot", s));
      lastVtkStep_ = s;
    }
  }
}

static void writeGrainsCsv(const fs::path& file, const dem::World& world) {
  CsvWriter w(file, grainsColumns());
  const dem::GrainStore& g = world.grains();
  for (std::size_t i = 0; i < g.size(); ++i) {
    const Vec3 axis = g.rot[i] * Vec3::UnitX();
    const char* shape = geom::shapeClassName(static_cast<geom::ShapeClass>(g.shapeClass[i]));
    w.writeRow({g.id[i], g.pos[i].x() * kToUm, g.pos[i].y() * kToUm, g.pos[i].z() * kToUm,
                2.0 * g.lc[i] * kToUm, shape, dem::kMaterials[g.material[i]].name, axis.x(),
                axis.y(), axis.z()});
  }
}

void RunOutput::writeStart(const saw::SawingProcess& process) {
  writeFileAtomic(dir_ / "config.toml", toToml(config_));
  writeGrainsCsv(dir_ / "grains_start.csv", process.world());
  const auto v = process.profile().vertices();
  for (std::size_t i = 0; i < v.size(); ++i)
    profile_->writeRow({0, static_cast<int>(i), v[i].x() * kToUm, v[i].y() * kToUm});
  writeVtk(process, 0);
  writePvds();
}

void RunOutput::writeStep(const saw::SawingProcess& process) {
  const saw::StepRecord& r = process.steps().back();
  steps_->writeRow({r.step,
                    r.time,
                    r.kerfWidth * kToUm,
                    r.crackWidth * kToUm,
                    r.maxRate * kToUm,
                    r.scale,
                    r.feed * kToUm,
                    r.wireX * kToUm,
                    r.wireY * kToUm,
                    r.grainsInZone,
                    r.grainsLost,
                    r.events,
                    r.contacts,
                    r.moved ? 1 : 0,
                    r.demSteps,
                    r.wallSeconds,
                    r.wireGap * kToUm,
                    r.removedVolume * kToUm3,
                    r.wireLoadShare,
                    r.grainImpulse,
                    r.wireRemovedVolume * kToUm3});
  const auto& parts = process.partitions().back();
  const saw::IngotProfile& prof = process.profile();
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const saw::PartitionRecord& p = parts[k];
    partitions_->writeRow({r.step, static_cast<int>(k + 1),
                           prof.angle(static_cast<int>(k)) * 180.0 / M_PI, p.rate * kToUm,
                           p.depth * kToUm, p.events, p.maxForce * kToMN, p.crackDepth * kToUm});
  }
  for (const saw::RemovalEvent& e : process.lastEvents())
    events_->writeRow(
        {r.step, e.peakTime, e.partition + 1, e.grain, e.maxForce * kToMN, e.startTime, e.endTime});
  const auto v = prof.vertices();
  for (std::size_t i = 0; i < v.size(); ++i)
    profile_->writeRow({r.step, static_cast<int>(i), v[i].x() * kToUm, v[i].y() * kToUm});
  const int every = config_.output.vtk_every;
  if (every > 0 && r.step % every == 0) {
    writeVtk(process, r.step);
    writePvds();
  }
}

void RunOutput::writeVtk(const saw::SawingProcess& process, int step) {
  const dem::World& world = process.world();
  const dem::GrainStore& g = world.grains();
  PolyDataBuilder grains;
  for (std::size_t i = 0; i < g.size(); ++i) {
    const int faces = grains.addPolyhedron(world.shapes()[g.shape[i]], world.grainPose(i), kToUm);
    grains.addCellScalar("id", g.id[i], faces);
    grains.addCellScalar("material", g.material[i], faces);
    grains.addCellScalar("shape", g.shapeClass[i], faces);
    grains.addCellScalar("d_eq_um", 2.0 * g.lc[i] * kToUm, faces);
    grains.addCellVector("velocity_m_s", g.vel[i], faces);
    grains.addCellVector("force_N", g.force[i], faces);
  }
  PolyDataBuilder wire, ingot;
  const auto& parts = process.partitions();
  for (std::size_t k = 0; k < world.pieces().size(); ++k) {
    const dem::Piece& pc = world.pieces()[k];
    if (pc.kind == dem::PieceKind::Wire) {
      const int faces = wire.addPolyhedron(world.shapes()[pc.shape], world.piecePose(k), kToUm);
      wire.addCellVector("velocity_m_s", world.wire().velocity, faces);
      continue;
    }
    const int faces = ingot.addPolyhedron(world.shapes()[pc.shape], world.piecePose(k), kToUm);
    double rate = 0.0, crack = 0.0;
    if (!parts.empty()) {
      rate = parts.back()[pc.partition].rate * kToUm;
      crack = parts.back()[pc.partition].crackDepth * kToUm;
    }
    ingot.addCellScalar("partition", pc.partition + 1, faces);
    ingot.addCellScalar("rate_um_s", rate, faces);
    ingot.addCellScalar("crack_depth_um", crack, faces);
  }
  grains.write(dir_ / "vtk" / stepFile("grains", step));
  wire.write(dir_ / "vtk" / stepFile("wire", step));
  ingot.write(dir_ / "vtk" / stepFile("ingot", step));
  if (step != lastVtkStep_) {
    const double t = step * config_.process.period_us * 1e-6;
    vtkGrains_.emplace_back(t, stepFile("grains", step));
    vtkWire_.emplace_back(t, stepFile("wire", step));
    vtkIngot_.emplace_back(t, stepFile("ingot", step));
    lastVtkStep_ = step;
  }
}

void RunOutput::writePvds() const {
  writePvd(dir_ / "vtk" / "grains.pvd", vtkGrains_);
  writePvd(dir_ / "vtk" / "wire.pvd", vtkWire_);
  writePvd(dir_ / "vtk" / "ingot.pvd", vtkIngot_);
}

void RunOutput::writeCheckpoint(saw::SawingProcess& process, double wallSeconds) {
  ArchiveWriter w;
  w.putTag("kerf-run");
  w.put(toToml(config_));
  const int step = process.stepsDone();
  w.put(step);
  ArchiveSaver s{w};
  process.serialize(s);
  // After the state: what only the end phase needs (forces.csv), so that a run killed in
  // its end phase ends with the same files on --resume. A checkpoint written before kerf
  // had this section ends here; it still loads (with no force samples).
  w.putTag("force-samples");
  w.put(process.lastForceSamples());
  w.putTag("wall-time");
  w.put(wallSeconds);
  saveCheckpoint(dir_ / kCheckpointFile, w);
}

int loadRunCheckpoint(const fs::path& dir, saw::SawingProcess& process, bool branch,
                      double* wallSeconds) {
  ArchiveReader r = loadCheckpoint(dir / kCheckpointFile);
  r.expectTag("kerf-run");
  std::string toml;
  r.get(toml);
  if (branch) {
    // The keys a branch may change are copied from the new config onto the saved one;
    // what is left must be identical (grain count and shapes, partitions, wire geometry).
    Config saved = parseConfig(toml, "the checkpoint's config");
    const Config& now = process.config();
    saved.name = now.name;
    saved.deviations = now.deviations;
    saved.contact = now.contact;
    saved.removal = now.removal;
    saved.process = now.process;
    saved.output = now.output;
    saved.wire.speed_m_s = now.wire.speed_m_s;
    saved.wire.pressure_MPa = now.wire.pressure_MPa;
    saved.wire.damping_time_s = now.wire.damping_time_s;
    saved.wire.ingot_removal = now.wire.ingot_removal;
    saved.ingot.update = now.ingot.update;
    if (toToml(saved) != toToml(now))
      throw CheckpointError("checkpoint in " + dir.string() +
                            ": --branch may change only contact, removal, process and output keys, "
                            "ingot.update and the wire's speed, pressure, damping and "
                            "ingot_removal; the others shape the saved state and must stay");
  } else if (toToml(parseConfig(toml, "the checkpoint's config")) != toToml(process.config())) {
    // Compared by value, re-rendered by this kerf: a checkpoint stays resumable when only
    // the comments `kerf config` prints (meanings, allowed values) have changed.
    throw CheckpointError("checkpoint in " + dir.string() +
                          " was written with another configuration; resume with the run's own "
                          "config.toml or start a new output directory");
  }
  int step = 0;
  r.get(step);
  // A valid checksum says the file is as written, not that a kerf wrote it: every field
  // is checked before anything (the CSV files, the next steps) relies on it.
  try {
    if (step < 0) throw std::runtime_error("step = " + std::to_string(step) + " is negative");
    ArchiveLoader l{r};
    process.serialize(l);
    std::vector<saw::ForceSample> samples;
    double wall = 0.0;
    if (!r.atEnd()) {
      r.expectTag("force-samples");
      r.get(samples);
      r.expectTag("wall-time");
      r.get(wall);
      if (!(wall >= 0.0 && wall < 1e12))  // 30000 years
        throw std::runtime_error(fmt::format("wall time = {} s is impossible", wall));
    }
    r.expectEnd();
    if (wallSeconds != nullptr) *wallSeconds = wall;
    process.checkRestored(step);
    process.restoreForceSamples(samples);
  } catch (const CheckpointError&) {
    throw;
  } catch (const std::exception& e) {
    throw CheckpointError(fmt::format("checkpoint in {} holds an impossible state: {}; it is "
                                      "not resumed and the run's files are left as they are",
                                      dir.string(), e.what()));
  }
  process.restored();
  return step;
}

void RunOutput::writeEnd(const saw::SawingProcess& process, const saw::Results& results,
                         double wallSeconds) {
  writeGrainsCsv(dir_ / "grains_end.csv", process.world());
  {
    CsvWriter f(dir_ / "forces.csv", forcesColumns());
    for (const saw::ForceSample& s : process.lastForceSamples())
      f.writeRow({s.time, s.grain, s.partition + 1, s.force * kToMN});
  }
  if (lastVtkStep_ != process.stepsDone()) {
    writeVtk(process, process.stepsDone());
    writePvds();
  }
  const nlohmann::json j = summaryJson(config_, results, process.steps(), wallSeconds,
                                       &process.setup(), process.world().wire().position);
  writeFileAtomic(dir_ / "summary.json", j.dump(2) + "\n");
}

nlohmann::json summaryJson(const Config& config, const saw::Results& r,
                           const std::vector<saw::StepRecord>& steps, double wallSeconds,
                           const saw::SetupInfo* setup, const Vec3& wireCentreEnd) {
  nlohmann::json j;
  j["name"] = config.name;
  j["sawing_rate_um_s"] = r.sawingRate * kToUm;
  j["rate_per_wire_speed"] = r.ratePerWireSpeed;
  j["kerf_width_um"] = r.kerfWidth * kToUm;
  j["crack_width_um"] = r.crackWidth * kToUm;
  j["converged"] = r.converged;
  j["stop_reason"] = r.stopReason;
  j["stop_detail"] = r.stopDetail;
  j["feed_rate_um_s"] = r.feedRate * kToUm;
  j["time_weighted_sawing_rate_um_s"] = r.timeWeightedSawingRate * kToUm;
  j["window_process_time_s"] = r.windowProcessTime;
  j["window_wire_load_share"] = r.windowWireLoadShare;
  j["window_wire_removal_share"] = r.windowWireRemovalShare;
  j["steps"] = r.steps;
  j["grains_lost"] = r.grainsLost;
  j["wall_time_s"] = wallSeconds;
  j["deviations"] = config.deviations;
  j["differences_from_paper"] = differencesFromPaper(config);
  j["window_steps"] = r.windowSteps;
  j["mean_kerf_width_um"] = r.meanKerfWidth * kToUm;
  j["front_mean_rate_um_s"] = r.frontMeanRate * kToUm;
  j["window_events"] = r.windowEvents;
  j["max_event_force_mN"] = r.maxEventForce * kToMN;
  j["wire_gap_um"] = steps.empty() ? 0.0 : steps.back().wireGap * kToUm;
  j["window_wire_contact_steps"] = r.windowWireContactSteps;
  j["window_wire_bearing_steps"] = r.windowWireBearingSteps;
  j["window_removal_rate_um3_s"] = r.windowRemovalRate * kToUm3;
  j["run_removal_rate_um3_s"] = r.runRemovalRate * kToUm3;
  j["removed_volume_um3"] = r.removedVolume * kToUm3;
  j["feed_um"] = steps.empty() ? 0.0 : steps.back().feed * kToUm;
  j["sine_fit"] = {{"a_um_s", r.fit.a * kToUm},
                   {"b_um_s", r.fit.b * kToUm},
                   {"c_um_s", r.fit.c * kToUm},
                   {"theta_at_max_deg", r.fit.thetaAtMax * 180.0 / M_PI},
                   {"rms_um_s", r.fit.rms * kToUm},
                   {"partitions",
                    {config.ingot.flank_partitions + 1,
                     config.ingot.flank_partitions + config.ingot.front_partitions}}};
  j["critical_force_mN"] = config.removal.critical_force_mN;
  j["wire_centre_start_um"] = {0.0, 0.0};
  j["wire_diameter_um"] = config.wire.diameter_um;
  j["wire_speed_m_s"] = config.wire.speed_m_s;
  j["pressure_MPa"] = config.wire.pressure_MPa;
  j["wire_centre_end_um"] = {wireCentreEnd.x() * kToUm, wireCentreEnd.y() * kToUm};
  std::vector<double> rates, cracks;
  for (double v : r.meanRate) rates.push_back(v * kToUm);
  for (double v : r.crackDepth) cracks.push_back(v * kToUm);
  j["mean_partition_rate_um_s"] = rates;
  j["crack_depth_um"] = cracks;
  auto orient = [](const analysis::OrientationStats& o) {
    return nlohmann::json{{"count", o.count},
                          {"mean_abs_cos", o.meanAbsCos},
                          {"order_parameter", o.order},
                          {"histogram_bin_deg", o.binWidthDeg},
                          {"histogram", o.histogram}};
  };
  j["orientation_all"] = orient(r.orientationAll);
  j["orientation_prolate"] = orient(r.orientationProlate);
  if (setup != nullptr) {
    j["sic_grains"] = setup->sicGrains;
    j["debris_grains"] = setup->debrisGrains;
    j["initial_volume_fraction"] = setup->initialVolumeFraction;
    j["time_step_s"] = setup->timeStep;
    j["dem_steps_per_period"] = setup->demStepsPerPeriod;
    j["lapping_force_N"] = setup->lappingForce;
    j["placement"] = setup->placement;
  }
  return j;
}

ReportedRun reportRun(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw std::runtime_error("no run directory " + dir.string());
  ReportedRun out;
  out.config = loadConfig(dir / "config.toml");
  {
    // The tables must be whole and consistent, and no shorter than the summary they would
    // replace (a cut file must not overwrite a good summary.json).
    const std::size_t rows = wholeLines(dir / "steps.csv").rowCount();
    if (rows == 0)
      throw CsvError((dir / "steps.csv").string() + ": no steps (header only); nothing to report");
    checkRunTables(dir, out.config, static_cast<int>(rows), false);
    if (fs::exists(dir / "summary.json")) {
      int had = 0;
      try {
        had = nlohmann::json::parse(readFile(dir / "summary.json")).value("steps", 0);
      } catch (const std::exception&) {  // an unreadable summary is what a report replaces
      }
      if (had > static_cast<int>(rows))
        throw CsvError(fmt::format(
            "{}: {} steps, but summary.json reports {}: the tables are cut; summary.json is left "
            "as it is",
            (dir / "steps.csv").string(), rows, had));
    }
  }
  const CsvReader steps(dir / "steps.csv");
  const CsvReader parts(dir / "partitions.csv");
  const CsvReader prof(dir / "profile.csv");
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
  const int np = out.config.ingot.flank_partitions * 2 + out.config.ingot.front_partitions;
  std::vector<std::vector<saw::PartitionRecord>> p(rec.size(),
                                                   std::vector<saw::PartitionRecord>(np));
  for (std::size_t i = 0; i < parts.rowCount(); ++i) {
    const int s = static_cast<int>(parts.number(i, "step")) - 1;
    const int k = static_cast<int>(parts.number(i, "partition")) - 1;
    if (s < 0 || s >= static_cast<int>(rec.size()) || k < 0 || k >= np) continue;
    p[s][k].rate = parts.number(i, "rate_um_s") / kToUm;
    p[s][k].depth = parts.number(i, "depth_um") / kToUm;
    p[s][k].events = static_cast<int>(parts.number(i, "events"));
    p[s][k].maxForce = parts.number(i, "max_force_mN") / kToMN;
    p[s][k].crackDepth = parts.number(i, "crack_depth_um") / kToUm;
  }
  // The profile of every step (profile.csv: one block per step, wire re-centred at y = 0).
  std::map<int, std::vector<Vec2>> blocks;
  for (std::size_t i = 0; i < prof.rowCount(); ++i)
    blocks[static_cast<int>(prof.number(i, "step"))].emplace_back(prof.number(i, "x_um") / kToUm,
                                                                  prof.number(i, "y_um") / kToUm);
  const int ff = out.config.ingot.flank_partitions, fl = ff + out.config.ingot.front_partitions - 1;
  if (!steps.hasColumn("wire_gap_um")) {
    // Written before kerf had the column: the same distance, from the stored profiles.
    const double rw = 0.5 * out.config.wire.diameter_um / kToUm;
    for (saw::StepRecord& s : rec)
      if (auto b = blocks.find(s.step); b != blocks.end() && b->second.size() >= 2)
        s.wireGap = saw::IngotProfile(b->second, ff, fl).distanceTo(Vec2(s.wireX, 0.0)) - rw;
  }
  if (!steps.hasColumn("removed_volume_um3") && fs::exists(dir / "events.csv")) {
    // Written before kerf had the column: the same sums, from the events' forces.
    const saw::RemovalModel removal(out.config.removal);
    const CsvReader ev(dir / "events.csv");
    for (std::size_t i = 0; i < ev.rowCount(); ++i) {
      const int s = static_cast<int>(ev.number(i, "step")) - 1;
      if (s >= 0 && s < static_cast<int>(rec.size()))
        rec[s].removedVolume += removal.removedVolume(ev.number(i, "max_force_mN") / kToMN);
    }
  }
  const int last = rec.empty() ? 0 : rec.back().step;
  std::vector<Vec2> verts = blocks.count(last) ? blocks[last] : std::vector<Vec2>{};
  // The layout's own profile with the stored vertices: the radial directions of the
  // update (and so the crack width) are then exactly the run's.
  saw::IngotProfile finalProfile = saw::IngotProfile::initialKerf(
      Vec2::Zero(), 0.5 * out.config.wire.diameter_um / kToUm,
      out.config.ingot.initial_gap_um / kToUm, out.config.ingot.flank_partitions,
      out.config.ingot.front_partitions);
  if (verts.size() != finalProfile.vertices().size())
    throw std::runtime_error(fmt::format(
        "{}: the last step's profile has {} vertices, but the config's layout has {} "
        "(ingot.flank_partitions, ingot.front_partitions): the files do not belong together",
        (dir / "profile.csv").string(), verts.size(), finalProfile.vertices().size()));
  finalProfile.setVertices(verts);
  std::vector<Vec3> axes;
  std::vector<std::uint8_t> classes;
  Vec3 wireEnd = Vec3::Zero();
  if (fs::exists(dir / "grains_end.csv")) {
    const CsvReader g(dir / "grains_end.csv");
    for (std::size_t i = 0; i < g.rowCount(); ++i) {
      if (g.text(i, "material") != "SiC") continue;
      axes.emplace_back(g.number(i, "axis_x"), g.number(i, "axis_y"), g.number(i, "axis_z"));
      const std::string& sh = g.text(i, "shape");
      classes.push_back(sh == "prolate" ? 1 : sh == "oblate" ? 2 : 0);
    }
  }
  const int lost = rec.empty() ? 0 : rec.back().grainsLost;
  out.results = saw::evaluateRun(out.config, rec, p, finalProfile, axes, classes, lost);
  double wall = 0.0;
  if (fs::exists(dir / "summary.json")) {
    const auto old = nlohmann::json::parse(readFile(dir / "summary.json"));
    wall = old.value("wall_time_s", 0.0);
    if (old.contains("wire_centre_end_um"))
      wireEnd = Vec3(old["wire_centre_end_um"][0].get<double>() / kToUm,
                     old["wire_centre_end_um"][1].get<double>() / kToUm, 0.0);
  }
  out.summary = summaryJson(out.config, out.results, rec, wall, nullptr, wireEnd);
  if (fs::exists(dir / "summary.json")) {
    // Facts of the set-up are not in the CSV files: keep them from the run's summary.
    const auto old = nlohmann::json::parse(readFile(dir / "summary.json"));
    for (const char* k : {"sic_grains", "debris_grains", "initial_volume_fraction", "time_step_s",
                          "dem_steps_per_period", "lapping_force_N", "placement"})
      if (old.contains(k)) out.summary[k] = old[k];
  }
  return out;
}

}  // namespace kerf::io
