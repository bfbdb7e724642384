// kerf._core: the C++ side of the Python module `kerf` (python/kerf/). It runs the same
// code as the command line: config resolution and checks (config::resolveConfig), the run
// driver of `kerf run` (app/run_common: outputs, checkpoints, Ctrl-C), the checkpoint
// reader, the grain generator. Bad input raises ValueError with the CLI's message; the GIL
// is released while the core runs.
#include <fmt/format.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <filesystem>
#include <string>
#include <vector>

#include "command.hpp"
#include "kerf/config/config_toml.hpp"
#include "kerf/config/presets.hpp"
#include "kerf/dem/state_hash.hpp"
#include "kerf/geom/grains.hpp"
#include "kerf/output/checkpoint.hpp"
#include "kerf/output/resume_checks.hpp"
#include "kerf/output/run_files.hpp"
#include "kerf/platform/team_size.hpp"
#include "kerf/saw/process.hpp"
#include "run_common.hpp"

namespace py = pybind11;
namespace fs = std::filesystem;

namespace {

using kerf::Config;

namespace app = kerf::app;
namespace config = kerf::config;
namespace output = kerf::output;
namespace platform = kerf::platform;

/// `kerf config`'s resolution: the TOML it prints and, per key, (key, unit, meaning,
/// allowed).
py::tuple resolvedConfig(const std::string& file, const std::string& preset,
                         const std::vector<std::string>& sets) {
  std::string from;
  const Config config = config::resolveConfig(config::ConfigRequest{preset, file, sets}, &from);
  py::list keys;
  for (const auto& k : config::configKeys())
    keys.append(py::make_tuple(k.key, k.unit, k.meaning, k.allowed));
  return py::make_tuple(config::toToml(config), keys, from);
}

/// Puts the OpenMP team size back when it goes out of scope.
struct TeamRestore {
  int size = platform::teamSize();
  TeamRestore() = default;
  TeamRestore(const TeamRestore&) = delete;
  TeamRestore& operator=(const TeamRestore&) = delete;
  ~TeamRestore() { platform::setTeamSize(size); }
};

/// One `kerf run` (or `kerf run --resume`): returns (exit code, run directory). `progress`
/// (or None) is called after each step with the step's record, holding the GIL.
py::tuple runOnce(const std::string& file, const std::string& preset,
                  const std::vector<std::string>& sets, const std::string& out, int threads,
                  bool resume, bool quiet, bool figures, const py::object& progress) {
  app::RunOptions o;
  o.config = file;
  o.preset = preset;
  o.sets = sets;
  o.out = out;
  o.threads = threads;
  o.resume = resume;
  o.quiet = quiet;
  o.figures = figures;
  if (!progress.is_none())
    o.onStep = [&progress](const kerf::saw::SawingProcess& process,
                           const kerf::saw::StepRecord& r) {
      const py::gil_scoped_acquire gil;
      py::dict d;
      d["step"] = r.step;
      d["max_steps"] = process.config().process.max_steps;
      d["time_s"] = r.time;
      d["kerf_width_um"] = r.kerfWidth * 1e6;
      d["crack_width_um"] = r.crackWidth * 1e6;
      d["wire_gap_um"] = r.wireGap * 1e6;
      d["events"] = r.events;
      d["grains_in_zone"] = r.grainsInZone;
      d["wall_s"] = r.wallSeconds;
      progress(d);
    };
  fs::path dir;
  int code = 0;
  {
    const py::gil_scoped_release nogil;
    // The run sets the process's OpenMP team (--threads, the free cores); the next run in
    // this process starts from the team before it, as a new `kerf run` process would.
    const TeamRestore team;
    code = app::runSimulation(o, &dir);
  }
  return py::make_tuple(code, dir.string());
}

/// The state of `dir`'s checkpoint as `kerf bench` hashes it (dem::grainStateHash of the
/// grains: positions, orientations, angular momenta, velocities), from a process built
/// with the checkpoint's own config.
std::string checkpointStateHash(const std::string& dir) {
  const py::gil_scoped_release nogil;
  const Config config = config::parseConfig(output::checkpointConfigToml(dir), dir);
  kerf::saw::SawingProcess process(config);
  double wall = 0.0;
  output::loadRunCheckpoint(dir, process, false, &wall);
  return fmt::format("{:016x}", kerf::dem::grainStateHash(process.world().grains()));
}

/// `kerf grains`' sample: grit, shape, count and seed checked as the config keys
/// grains.grit, grains.shape, grains.count and grains.seed are. Returns (columns, vertices
/// [um] per grain).
py::tuple drawGrains(const std::string& grit, const std::string& shape, int count,
                     std::uint64_t seed) {
  Config config;
  config::applyValue(config, "grains.grit", toml::value<std::string>(grit), "kerf.grains");
  config::applyValue(config, "grains.shape", toml::value<std::string>(shape), "kerf.grains");
  config::applyValue(config, "grains.count", toml::value<std::int64_t>(count), "kerf.grains");
  config::applyValue(config, "grains.seed",
                     toml::value<std::int64_t>(static_cast<std::int64_t>(seed)), "kerf.grains");
  if (const double need = count * output::kBytesPerGrain, have = output::memoryBudgetBytes();
      need > have)
    throw config::ConfigError(fmt::format(
        "count {}: needs about {:.3g} GB of memory, more than the {:.3g} GB this machine allows",
        count, need / 1e9, have / 1e9));
  std::vector<kerf::geom::Grain> grains;
  {
    const py::gil_scoped_release nogil;
    const kerf::geom::GritDistribution sizes(*kerf::geom::findGrit(config.grains.grit));
    const kerf::geom::ShapeParams params;
    kerf::geom::Rng rng(config.grains.seed);
    const auto mode = *kerf::geom::parseShapeMode(config.grains.shape);
    grains.reserve(static_cast<std::size_t>(count));
    for (int i = 0; i < count; ++i)
      grains.push_back(kerf::geom::drawGrain(mode, sizes, params, rng));
  }
  constexpr double kUm = 1e6;
  std::vector<std::string> shapes;
  std::vector<double> dEq, volume, circumradius, aspect;
  std::vector<int> faces, vertexCount;
  py::list vertices;
  for (const auto& g : grains) {
    shapes.emplace_back(kerf::geom::shapeClassName(g.shapeClass));
    dEq.push_back(g.dEq * kUm);
    volume.push_back(g.shape.volume() * kUm * kUm * kUm);
    circumradius.push_back(g.shape.circumradius() * kUm);
    faces.push_back(static_cast<int>(g.shape.faces().size()));
    vertexCount.push_back(static_cast<int>(g.shape.vertices().size()));
    aspect.push_back(kerf::geom::aspectRatio(g.shape));
    const auto& v = g.shape.vertices();
    py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
    auto m = a.mutable_unchecked<2>();
    for (std::size_t i = 0; i < v.size(); ++i)
      for (int c = 0; c < 3; ++c) m(static_cast<py::ssize_t>(i), c) = v[i][c] * kUm;
    vertices.append(a);
  }
  py::dict columns;
  columns["shape"] = shapes;
  columns["d_eq_um"] = py::array(py::cast(dEq));
  columns["volume_um3"] = py::array(py::cast(volume));
  columns["circumradius_um"] = py::array(py::cast(circumradius));
  columns["faces"] = py::array(py::cast(faces));
  columns["vertices"] = py::array(py::cast(vertexCount));
  columns["aspect_ratio"] = py::array(py::cast(aspect));
  return py::make_tuple(columns, vertices);
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "kerf's C++ core (config, run driver, checkpoints, grains); use the package `kerf`";
  m.attr("__version__") = KERF_VERSION;
  m.attr("exit_interrupted") = static_cast<int>(platform::ExitCode::kInterrupted);
  m.attr("exit_failed") = static_cast<int>(platform::ExitCode::kFailed);
  m.attr("checkpoint_file") = std::string(output::kCheckpointFile);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const app::BadInput& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const config::ConfigError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const output::CheckpointError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  m.def("resolved_config", &resolvedConfig, py::arg("file"), py::arg("preset"), py::arg("sets"));
  m.def("run", &runOnce, py::arg("file"), py::arg("preset"), py::arg("sets"), py::arg("out"),
        py::arg("threads"), py::arg("resume"), py::arg("quiet"), py::arg("figures"),
        py::arg("progress"));
  m.def("state_hash", &checkpointStateHash, py::arg("dir"));
  m.def("grains", &drawGrains, py::arg("grit"), py::arg("shape"), py::arg("count"),
        py::arg("seed"));
  m.def("presets", [] {
    py::list l;
    for (const auto& p : config::presets()) l.append(py::make_tuple(p.name, p.description));
    return l;
  });
}
