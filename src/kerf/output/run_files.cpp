#include "kerf/output/run_files.hpp"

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

#include "kerf/config/config_toml.hpp"
#include "kerf/output/checkpoint.hpp"
#include "kerf/output/units.hpp"
#include "kerf/output/vtk.hpp"

namespace kerf::output {
namespace fs = std::filesystem;
namespace {
using namespace units;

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
    // Re-list the VTK files written up to the checkpoint: a step's three files, each whole
    // (atomic). The checkpoint's own step counts only where a step writes VTK (written
    // before that checkpoint); else its files, if any, are the end phase's, which the end
    // phase writes again (a kill may have cut it between them or before the .pvd files).
    const int every = config_.output.vtk_every;
    for (int s = 0; s <= resumeStep; ++s) {
      bool all = true;
      for (const char* what : {"grains", "wire", "ingot"})
        all = all && fs::is_regular_file(dir_ / "vtk" / stepFile(what, s));
      const bool written = s == 0 || (every > 0 && s % every == 0);
      if (!all || (s == resumeStep && !written)) continue;
      const double t = s * config_.process.period_us * 1e-6;
      vtkGrains_.emplace_back(t, stepFile("grains", s));
      vtkWire_.emplace_back(t, stepFile("wire", s));
      vtkIngot_.emplace_back(t, stepFile("ingot", s));
      lastVtkStep_ = s;
    }
  }
}

// Whole or not at all (atomic): a kill leaves no cut table for a resume to take as written.
static void writeGrainsCsv(const fs::path& file, const dem::World& world) {
  CsvWriter w = CsvWriter::inMemory(grainsColumns(), file);
  const dem::GrainStore& g = world.grains();
  for (std::size_t i = 0; i < g.size(); ++i) {
    const Vec3 axis = g.rot[i] * Vec3::UnitX();
    const char* shape = geom::shapeClassName(static_cast<geom::ShapeClass>(g.shapeClass[i]));
    w.writeRow({g.id[i], g.pos[i].x() * kToUm, g.pos[i].y() * kToUm, g.pos[i].z() * kToUm,
                2.0 * g.lc[i] * kToUm, shape, dem::kMaterials[g.material[i]].name, axis.x(),
                axis.y(), axis.z()});
  }
  platform::writeFileAtomic(file, w.text());
}

void RunOutput::writeStart(const saw::SawingProcess& process) {
  platform::writeFileAtomic(dir_ / "config.toml", config::toToml(config_));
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
  w.put(config::toToml(config_));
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
    Config saved = config::parseConfig(toml, "the checkpoint's config");
    const Config& now = process.config();
    saved.name = now.name;
    saved.deviations = now.deviations;
    saved.contact = now.contact;
    saved.integrator = now.integrator;
    saved.removal = now.removal;
    saved.process = now.process;
    saved.output = now.output;
    saved.wire.speed_m_s = now.wire.speed_m_s;
    saved.wire.pressure_MPa = now.wire.pressure_MPa;
    saved.wire.damping_time_s = now.wire.damping_time_s;
    saved.wire.inertia_length_mm = now.wire.inertia_length_mm;
    saved.wire.ingot_removal = now.wire.ingot_removal;
    saved.ingot.update = now.ingot.update;
    if (config::toToml(saved) != config::toToml(now))
      throw CheckpointError(
          "checkpoint in " + dir.string() +
          ": --branch may change only contact, integrator, removal, process "
          "and output keys, ingot.update and the wire's speed, pressure, "
          "damping, inertia_length_mm and ingot_removal; the others shape the saved state and "
          "must stay");
  } else if (config::toToml(config::parseConfig(toml, "the checkpoint's config")) !=
             config::toToml(process.config())) {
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
    throw CheckpointError(
        fmt::format("checkpoint in {} holds an impossible state: {}; it is "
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
    CsvWriter f = CsvWriter::inMemory(forcesColumns(), dir_ / "forces.csv");
    for (const saw::ForceSample& s : process.lastForceSamples())
      f.writeRow({s.time, s.grain, s.partition + 1, s.force * kToMN});
    platform::writeFileAtomic(dir_ / "forces.csv", f.text());
  }
  if (lastVtkStep_ != process.stepsDone()) {
    writeVtk(process, process.stepsDone());
    writePvds();
  }
  const nlohmann::json j = summaryJson(config_, results, process.steps(), wallSeconds,
                                       &process.setup(), process.world().wire().position);
  platform::writeFileAtomic(dir_ / "summary.json", j.dump(2) + "\n");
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
  j["sine_offset_um_s"] = r.fit.c * kToUm;
  j["equivalent_feed_rate_um_s"] = r.equivalentFeedRate * kToUm;
  j["window_process_time_s"] = r.windowProcessTime;
  j["window_wire_load_share"] = r.windowWireLoadShare;
  j["window_wire_removal_share"] = r.windowWireRemovalShare;
  // null when the wire did not advance over the window (no feed to compare with)
  j["front_lag_fraction"] =
      std::isfinite(r.frontLagFraction) ? nlohmann::json(r.frontLagFraction) : nlohmann::json();
  j["steps"] = r.steps;
  j["grains_lost"] = r.grainsLost;
  j["wall_time_s"] = wallSeconds;
  j["deviations"] = config.deviations;
  j["differences_from_paper"] = config::differencesFromPaper(config);
  j["window_steps"] = r.windowSteps;
  j["mean_kerf_width_um"] = r.meanKerfWidth * kToUm;
  j["initial_kerf_width_um"] = r.initialKerfWidth * kToUm;
  j["kerf_widening_um"] = (r.kerfWidth - r.initialKerfWidth) * kToUm;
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
    j["inflow_volume_fraction"] = setup->inflowVolumeFraction;
    j["time_step_s"] = setup->timeStep;
    j["dem_steps_per_period"] = setup->demStepsPerPeriod;
    j["lapping_force_N"] = setup->lappingForce;
    j["placement"] = setup->placement;
  }
  return j;
}

}  // namespace kerf::output
