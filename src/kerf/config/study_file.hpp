#pragma once
// Study files for `kerf sweep` (format in docs/USER-GUIDE.md §6):
//
//   base = "quick"                  # a preset name, or a config file relative to the study
//                                   # file (default: the quick preset)
//   seeds = [1, 2]                  # grains.seed of every point (default: the base's seed)
//   [set]                           # fixed overrides applied to the base
//   "process.max_steps" = 60
//   [vary]                          # the grid is the product of these lists
//   "wire.pressure_MPa" = [0.1, 0.3, 0.5, 0.7]
//   "wire.speed_m_s" = [5, 10]
//   [[case]]                        # explicit cases (values that go together)
//   "grains.grit" = "F400"
//   "grains.count" = 1136
//   [plot]
//   x = "wire.pressure_MPa"         # default: the first varied key
//   curves = "wire.speed_m_s"       # one curve per value; default: the second varied key
//   results = ["rate_per_wire_speed", "kerf_width_um", "crack_width_um"]  # the default
//
// Keys may be quoted ("wire.speed_m_s") or written as tables/dotted keys. [[case]] and
// [vary] combine: every explicit case is run at every grid point (cases alone when there is
// no [vary], the grid alone when there is no [[case]]). A key may appear in only one of
// [set], [vary] and the cases; grains.seed comes from `seeds` only.
//
// Order of expand() (deterministic): explicit cases slowest (file order), then the grid
// with the first [vary] key (file order) slowest and the last fastest, then seeds fastest.
// Layering of each case: base -> [set] -> case -> grid point -> grains.seed, then validate().
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "kerf/config/config_toml.hpp"

namespace kerf::config {

/// One value in a study file.
using StudyValue = std::variant<bool, std::int64_t, double, std::string>;
/// As used in ids and "key=value" overrides: 0.3, 10, F400, true.
std::string studyValueText(const StudyValue& value);

struct StudySetting {
  std::string key;  // "section.key"
  StudyValue value;
};

struct StudyPlot {
  std::string x;                     // a varied key ("" when nothing varies)
  std::string curves;                // a varied key other than x, or "" (one curve)
  std::vector<std::string> results;  // summary fields, each a figure
};

struct Study {
  std::filesystem::path file;
  std::string name;   // the study file's stem
  std::string base;   // as written
  Config baseConfig;  // the base with [set] applied
  std::vector<std::uint64_t> seeds;
  std::vector<StudySetting> set;
  std::vector<std::pair<std::string, std::vector<StudyValue>>> vary;  // file order
  std::vector<std::vector<StudySetting>> cases;                       // file order
  StudyPlot plot;

  /// Keys that vary between points: the cases' keys (first seen first), then [vary]'s.
  std::vector<std::string> variedKeys() const;
  /// Parameter points (cases x grid); expand() returns points() * seeds.size() cases.
  std::size_t points() const;
};

/// One run of a study: a parameter point with one seed.
struct StudyCase {
  int index = 0;   // position in expand()'s list (`kerf sweep --case K`)
  int point = 0;   // parameter point; the same for every seed of it
  std::string id;  // stable, file-name safe: "c003-wire.pressure_MPa=0.3-wire.speed_m_s=10-s2"
  std::vector<std::string> overrides;  // "key=value" of the case and grid point, in order
  std::vector<std::string> values;     // valueText of each Study::variedKeys() in `config`
  std::uint64_t seed = 0;
  Config config;      // fully resolved and validated; name = "<study name>-<id>"
  std::string error;  // expandAll() only: why this case's config is invalid ("" = valid)
};

/// Reads a study file; ConfigError naming the file (and line) for every bad key or value.
Study loadStudy(const std::filesystem::path& file);
/// The same from text; `file` names it in errors and anchors a relative `base`.
Study parseStudy(std::string_view toml, const std::filesystem::path& file);
/// All runs, in the order documented above; ConfigError naming the study file and case
/// when a combination is invalid (e.g. thresholds out of order).
std::vector<StudyCase> expand(const Study& study);
/// The same list, but a case whose config is invalid comes back with `error` set (ids,
/// overrides, values as for a valid one) instead of throwing: one bad case of a sweep is
/// reported and does not stop the others.
std::vector<StudyCase> expandAll(const Study& study);

/// The numeric fields of summary.json that [plot] results may name.
const std::vector<std::string>& summaryFields();
/// [plot] results when not given.
const std::vector<std::string>& defaultPlotResults();

}  // namespace kerf::config
