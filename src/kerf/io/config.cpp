// The configuration key registry and TOML reading/writing (MODEL.md "Config").
#include "kerf/io/config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <sstream>
#include <variant>

#include "kerf/geom/grains.hpp"
#include "kerf/io/table.hpp"  // readFile
#include "kerf/saw/process.hpp"

namespace kerf::io {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------------------
// Allowed values

/// Closed or open interval of allowed numbers (ints use it too).
struct Range {
  double lo = -kInf, hi = kInf;
  bool loOpen = false, hiOpen = false;

  bool contains(double v) const {
    if (!std::isfinite(v)) return false;  // also rejects NaN
    if (loOpen ? !(v > lo) : !(v >= lo)) return false;
    if (hiOpen ? !(v < hi) : !(v <= hi)) return false;
    return true;
  }
  std::string text() const {
    const bool hasLo = std::isfinite(lo), hasHi = std::isfinite(hi);
    if (hasLo && hasHi)
      return fmt::format("in {}{}, {}{}", loOpen ? '(' : '[', lo, hi, hiOpen ? ')' : ']');
    if (hasLo) return fmt::format("{} {}", loOpen ? ">" : ">=", lo);
    if (hasHi) return fmt::format("{} {}", hiOpen ? "<" : "<=", hi);
    return "any finite number";
  }
};
constexpr Range anyNumber() {
  return {};
}
constexpr Range positive() {
  return {0.0, kInf, true, false};
}
constexpr Range atLeast(double lo) {
  return {lo, kInf, false, false};
}
constexpr Range closed(double lo, double hi) {
  return {lo, hi, false, false};
}
constexpr Range openClosed(double lo, double hi) {
  return {lo, hi, true, false};
}
constexpr Range closedOpen(double lo, double hi) {
  return {lo, hi, false, true};
}
constexpr Range open(double lo, double hi) {
  return {lo, hi, true, true};
}
// Seeds up to 2^53: exact as doubles (range checks) and as TOML (signed 64-bit) integers.
constexpr Range seedRange() {
  return {0.0, 9007199254740992.0, false, false};
}

const std::vector<std::string>* gritChoices() {
  return &allowedGrits();
}
const std::vector<std::string>* shapeChoices() {
  return &allowedShapes();
}
const std::vector<std::string>* updateChoices() {
  static const std::vector<std::string> c = {"radial", "normal"};
  return &c;
}
const std::vector<std::string>* lawChoices() {
  static const std::vector<std::string> c = {"nassauer_kuna", "volumetric"};
  return &c;
}
const std::vector<std::string>* wireRemovalChoices() {
  static const std::vector<std::string> c = {"preston", "none"};
  return &c;
}
const std::vector<std::string>* eventForceChoices() {
  static const std::vector<std::string> c = {"elastic", "total"};
  return &c;
}

// ---------------------------------------------------------------------------------------
// The registry

using FieldRef =
    std::variant<double*, int*, std::uint64_t*, bool*, std::string*, std::vector<std::string>*>;

struct KeySpec {
  std::string_view key;  // "section.key" (or "name", "deviations")
  FieldRef (*field)(Config&);
  std::string_view unit;
  std::string_view meaning;
  Range range = anyNumber();                               // numeric keys
  const std::vector<std::string>* (*choices)() = nullptr;  // string keys with a fixed set

  KeyType type() const {
    Config scratch;
    return static_cast<KeyType>(field(scratch).index());
  }
};

// Key name and accessor from the struct member, so a key is always spelled as its field.
#define KERF_KEY(section, member) \
#section "." #member, [](Config & c) -> FieldRef { return &c.section.member; }

// Counts that size arrays have upper bounds (issue 12): far above any useful model (the
// paper: 4800 grains, 64 wire sides, 41 partitions, 1 element, 400 steps, 4000 samples),
// and low enough that one key alone cannot ask for more memory than a machine has; the
// combination is estimated before a run (io::checkRunMemory).
const std::vector<KeySpec>& registry() {
  static const std::vector<KeySpec> keys = {
      {"name", [](Config& c) -> FieldRef { return &c.name; }, "",
       "name of the config, used for the default output directory (a file without it takes "
       "its file name)"},
      {"deviations", [](Config& c) -> FieldRef { return &c.deviations; }, "",
       "deviations from the paper's baseline, one line each (reported in summary.json)"},

      {KERF_KEY(domain, length_mm), "mm", "periodic length L of the zone along the wire (z)",
       positive()},

      {KERF_KEY(grains, grit), "",
       "FEPA grit of the SiC grains (size distribution, docs/MODEL.md 5)",
       anyNumber(), gritChoices},
      {KERF_KEY(grains, count), "",
       "SiC grains in the zone (paper: 4800 F800 at L = 1 mm; other grits by eq. 8)", closed(1, 1e6)},
      {KERF_KEY(grains, shape), "",
       "grain shape: normal (cube), prolate (2x1x1), oblate (2x2x1) or a mixture (paper sec. 6)",
       anyNumber(), shapeChoices},
      {KERF_KEY(grains, seed), "", "random seed of grain shapes, sizes and placement", seedRange()},
      {KERF_KEY(grains, debris_volume_fraction), "",
       "Si debris volume / SiC volume (paper: 0, 0.0567, 0.1137)", closed(0, 1)},
      {KERF_KEY(grains, replenish), "", "re-insert grains that leave through the flank ends"},
      {KERF_KEY(grains, cuts), "", "random cutting planes per grain (docs/MODEL.md 5)",
       closed(0, 64)},
      {KERF_KEY(grains, cut_depth_normal), "",
       "largest fraction of a normal grain's extent one cut removes", closedOpen(0, 1)},
      {KERF_KEY(grains, cut_depth_elongated), "", "the same for prolate and oblate grains",
       closedOpen(0, 1)},
      {KERF_KEY(grains, debris_d50_ratio), "", "median size of the Si debris / SiC median",
       openClosed(0, 1)},
      {KERF_KEY(grains, min_diameter_um), "um",
       "lower truncation of the SiC size distribution; 0 = the grit's ds94 (reduced models only)",
       atLeast(0)},
      {KERF_KEY(grains, zone_behind_wire_um), "um",
       "the zone ends this far behind the wire centre and moves with it (grains beyond have "
       "left); 0 = at the initial flank ends (docs/MODEL.md 5)",
       atLeast(0)},
      {KERF_KEY(grains, debris_min_diameter_um), "um",
       "lower truncation of the debris size distribution; 0 = its own ds94 (reduced models only)",
       atLeast(0)},

      {KERF_KEY(wire, diameter_um), "um", "wire diameter d_w", positive()},
      {KERF_KEY(wire, speed_m_s), "m/s", "axial wire speed v_w", positive()},
      {KERF_KEY(wire, pressure_MPa), "MPa",
       "lapping pressure p; lapping force p d_w L (docs/MODEL.md 6)",
       positive()},
      {KERF_KEY(wire, sides), "", "sides of the polygonal prisms that build the wire", closed(3, 4096)},
      {KERF_KEY(wire, damping_time_s), "s", "lateral damping time tau_w of the wire, c = M/tau_w",
       positive()},
      {KERF_KEY(wire, ingot_removal), "",
       "what a wire-ingot contact removes: preston (as much per unit normal impulse as the "
       "run's grains remove per unit of theirs) or none (it only carries load)",
       anyNumber(), wireRemovalChoices},

      {KERF_KEY(ingot, flank_partitions), "", "straight partitions on each flank of the kerf",
       closed(1, 10000)},
      {KERF_KEY(ingot, front_partitions), "",
       "partitions on the semicircular front (the sine fit uses them)", closed(3, 10000)},
      {KERF_KEY(ingot, thickness_um), "um", "thickness of a partition brick (> any overlap)",
       positive()},
      {KERF_KEY(ingot, elements_along_wire), "", "bricks per partition along z", closed(1, 1000)},
      {KERF_KEY(ingot, initial_gap_um), "um",
       "initial gap wire surface to kerf front, R0 = d_w/2 + gap", positive()},
      {KERF_KEY(ingot, update), "",
       "profile update: radial (the paper: vertices move radially, front elements widen) or "
       "normal (along each partition's normal with mitred joints; the earlier choice)",
       anyNumber(), updateChoices},

      {KERF_KEY(slurry, viscosity_Pa_s), "Pa s", "slurry viscosity eta (Stokes drag, eqs. 1-2)",
       positive()},
      {KERF_KEY(slurry, literal_shear_torque), "",
       "true: the paper's literal shear rate in the torque; false: half the vorticity"},

      {KERF_KEY(contact, restitution), "", "normal coefficient of restitution e", openClosed(0, 1)},
      {KERF_KEY(contact, friction), "", "Coulomb friction coefficient mu", atLeast(0)},
      {KERF_KEY(contact, stiffness_scale), "",
       "factor on E* of every contact (1 = real stiffness; < 1 softer, larger dt)", positive()},
      {KERF_KEY(contact, dt_safety), "",
       "C in dt = C min sqrt(m / k_ref), k_ref the law's reference stiffness (docs/MODEL.md 1)",
       openClosed(0, 1)},
      {KERF_KEY(contact, dt_s), "s", "DEM time step; 0 = automatic from dt_safety", atLeast(0)},
      {KERF_KEY(contact, skin_um), "um", "Verlet skin of the neighbour list", atLeast(0)},
      {KERF_KEY(contact, overlap_abort_fraction), "",
       "stop the run (exit 1) when an overlap exceeds this share of a grain's volume", openClosed(0, 1)},
      {KERF_KEY(contact, law), "",
       "normal force law: nassauer_kuna (F = k(x) E* sqrt(V delta), docs/MODEL.md 1) or volumetric "
       "(F = E* V / L_c, the earlier choice)",
       anyNumber(), lawChoices},

      {KERF_KEY(removal, critical_force_mN), "mN", "normal force that starts a removal event",
       positive()},
      {KERF_KEY(removal, release_force_mN), "mN",
       "force below which an event ends (< critical_force_mN)", positive()},
      {KERF_KEY(removal, alpha), "", "alpha in h = sqrt(alpha F / H) / tan(phi) (Table 2)",
       positive()},
      {KERF_KEY(removal, beta_star_um_per_N_n), "um/N^n", "beta* in c_L = beta* F^n (Table 2)",
       positive()},
      {KERF_KEY(removal, half_angle_deg), "deg", "indenter half angle phi (Table 2)", open(0, 90)},
      {KERF_KEY(removal, hardness_GPa), "GPa", "hardness H of Si (Table 2)", positive()},
      {KERF_KEY(removal, n), "", "exponent n in c_L = beta* F^n (Table 2)", positive()},
      {KERF_KEY(removal, crack_beta), "", "beta in crack depth l_c = (beta F / K_Ic)^(2/3)",
       positive()},
      {KERF_KEY(removal, toughness_MPa_sqrt_m), "MPa m^0.5", "fracture toughness K_Ic of Si",
       positive()},
      {KERF_KEY(removal, event_force), "",
       "force an event records: elastic (the elastic normal force) or total (with the dashpot)",
       anyNumber(), eventForceChoices},
      {KERF_KEY(removal, footprint_diameters), "",
       "width, in grain diameters, over which one event's V0 is spread along the profile "
       "about its contact point; 0 = all into the partition hit",
       closed(0, 10)},

      {KERF_KEY(process, period_us), "us", "DEM time per process step, Delta T", positive()},
      {KERF_KEY(process, max_depth_um), "um", "largest depth a partition moves per step, du*",
       positive()},
      {KERF_KEY(process, window_steps), "", "steps of the stationarity and evaluation window",
       atLeast(2)},
      {KERF_KEY(process, stationary_tolerance), "",
       "stationary when (max - min) / mean kerf width over the window is below this",
       openClosed(0, 1)},
      {KERF_KEY(process, max_steps), "", "process steps at most", closed(1, 1e7)},
      {KERF_KEY(process, min_steps), "", "process steps at least (no earlier stop)", atLeast(0)},
      {KERF_KEY(process, max_wire_contact_fraction), "",
       "stationary sawing: at most this fraction of the window's steps may end with the wire "
       "resting on the ingot",
       closed(0, 1)},
      {KERF_KEY(process, max_front_lag_fraction), "",
       "stationary sawing: the wire-ingot gap may change over the window by less than this "
       "fraction of the wire's feed (the front advances with the wire)",
       positive()},

      {KERF_KEY(output, vtk_every), "",
       "VTK output every this many steps, plus start and end (0: start and end only)", atLeast(0)},
      {KERF_KEY(output, force_samples), "", "grain-ingot force samples kept (Fig. 9)", closed(0, 1e7)},
  };
  return keys;
}
#undef KERF_KEY

const KeySpec* findSpec(std::string_view key) {
  for (const auto& s : registry())
    if (s.key == key) return &s;
  return nullptr;
}

std::string_view sectionOf(std::string_view key) {
  const auto dot = key.find('.');
  return dot == std::string_view::npos ? std::string_view{} : key.substr(0, dot);
}

bool isSection(std::string_view name) {
  const auto& s = configSections();
  return std::find(s.begin(), s.end(), name) != s.end();
}

// ---------------------------------------------------------------------------------------
// Text helpers

std::string lower(std::string_view s) {
  std::string out(s);
  for (auto& ch : out) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return out;
}

std::size_t editDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

/// Closest of `candidates` (case-insensitive edit distance; a candidate that extends the
/// typed name, as "wire.speed" -> "wire.speed_m_s" when the unit was left off, counts as
/// closest). "" when nothing is within about a third of the name.
std::string closest(std::string_view typed, const std::vector<std::string>& candidates) {
  const std::string t = lower(typed);
  std::string best;
  std::size_t bestDist = std::numeric_limits<std::size_t>::max();
  for (const auto& c : candidates) {
    const std::string lc = lower(c);
    // Doubled distances, so that an extension (distance 1/2) beats an equal edit distance.
    std::size_t d = 2 * editDistance(t, lc);
    if (t.size() >= 3 && lc.rfind(t, 0) == 0) d = std::min<std::size_t>(d, 1);
    if (d < bestDist) bestDist = d, best = c;
  }
  // A name of one or two letters is too short to guess from: only an exact match.
  const std::size_t limit = t.size() < 3 ? 0 : 2 * std::max<std::size_t>(2, t.size() / 3);
  return bestDist <= limit ? best : std::string{};
}

std::string joined(const std::vector<std::string>& v, std::string_view sep = ", ") {
  std::string out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) out += sep;
    out += v[i];
  }
  return out;
}

/// TOML basic string with escapes.
std::string tomlString(std::string_view s) {
  std::string out = "\"";
  for (const char ch : s) {
    switch (ch) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\f':
        out += "\\f";
        break;
      default:
        if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f)
          out += fmt::format("\\u{:04X}", static_cast<unsigned>(static_cast<unsigned char>(ch)));
        else
          out += ch;
    }
  }
  return out + "\"";
}

/// Shortest text that reads back as the same double ("0.3", "2e-06", "10").
std::string numberText(double v) {
  return fmt::format("{}", v);
}

/// The same, but always a TOML float ("10.0", not "10").
std::string tomlFloat(double v) {
  std::string s = numberText(v);
  if (s.find_first_of(".eEni") == std::string::npos) s += ".0";  // n, i: nan, inf
  return s;
}

std::string listText(const std::vector<std::string>& v) {
  std::vector<std::string> q;
  for (const auto& s : v) q.push_back(tomlString(s));
  std::string out = "[";  // appended piecewise: GCC 12 warns (-Wrestrict) on "[" + s + "]"
  out += joined(q);
  out += ']';
  return out;
}

/// What a TOML node holds, for "expected a number, got string \"fast\"".
std::string describe(const toml::node& node) {
  std::ostringstream text;
  if (auto* s = node.as_string()) return "string " + tomlString(s->get());
  if (node.is_table()) return "a table";
  node.visit([&text](auto&& n) { text << n; });
  if (node.is_integer()) return "integer " + text.str();
  if (node.is_floating_point()) return "float " + text.str();
  if (node.is_boolean()) return "boolean " + text.str();
  if (node.is_array()) return "array " + text.str();
  return "date/time " + text.str();
}

/// "file.toml:12" when the node knows its line, else just the source.
std::string where(std::string_view source, const toml::source_region& region) {
  if (region.begin.line > 0 && region.path) return fmt::format("{}:{}", source, region.begin.line);
  return std::string(source);
}

std::string unitSuffix(const KeySpec& spec) {
  return spec.unit.empty() ? std::string{} : fmt::format(" {}", spec.unit);
}

/// What a key allows; with the unit for error messages ("> 0 m/s"), without it where the
/// unit is printed beside it.
std::string allowedText(const KeySpec& spec, bool withUnit = true) {
  switch (spec.type()) {
    case KeyType::Bool:
      return "true or false";
    case KeyType::StringList:
      return "a list of strings";
    case KeyType::String:
      return spec.choices ? "one of " + joined(*spec.choices()) : "any string";
    case KeyType::Int:
    case KeyType::UInt64:
      return "an integer " + spec.range.text();
    case KeyType::Double:
      return spec.range.text() + (withUnit ? unitSuffix(spec) : "");
  }
  return {};
}

[[noreturn]] void typeError(std::string_view at, const KeySpec& spec, std::string_view expected,
                            const toml::node& node) {
  throw ConfigError(
      fmt::format("{}: {}: expected {}, got {}", at, spec.key, expected, describe(node)));
}

[[noreturn]] void rangeError(std::string_view at, const KeySpec& spec, std::string_view value) {
  throw ConfigError(fmt::format("{}: {} = {} is out of range; allowed: {}", at, spec.key, value,
                                allowedText(spec)));
}

void checkNumber(std::string_view at, const KeySpec& spec, double v, std::string_view text) {
  if (!spec.range.contains(v)) rangeError(at, spec, text);
}

void checkString(std::string_view at, const KeySpec& spec, const std::string& v) {
  if (!spec.choices) return;
  const auto& c = *spec.choices();
  if (std::find(c.begin(), c.end(), v) != c.end()) return;
  std::string hint;
  if (auto near = closest(v, c); !near.empty()) hint = fmt::format(" (did you mean '{}'?)", near);
  throw ConfigError(fmt::format("{}: {} = {} is not allowed{}; allowed: one of {}", at, spec.key,
                                tomlString(v), hint, joined(c)));
}

/// Checks one field's current value (validate(): configs built in code skip applyValue).
void checkField(std::string_view at, const KeySpec& spec, const Config& config) {
  const FieldRef ref = spec.field(const_cast<Config&>(config));  // read only
  std::visit(
      [&](auto* p) {
        using T = std::remove_pointer_t<decltype(p)>;
        if constexpr (std::is_same_v<T, double> || std::is_same_v<T, int>)
          checkNumber(at, spec, static_cast<double>(*p), numberText(static_cast<double>(*p)));
        else if constexpr (std::is_same_v<T, std::uint64_t>)
          checkNumber(at, spec, static_cast<double>(*p), fmt::format("{}", *p));
        else if constexpr (std::is_same_v<T, std::string>)
          checkString(at, spec, *p);
      },
      ref);
}

[[noreturn]] void unknownKey(std::string_view at, std::string_view key) {
  const std::string_view section = sectionOf(key);
  if (!section.empty() && !isSection(section)) {
    std::string hint;
    if (auto near = closest(section, configSections()); !near.empty())
      hint = fmt::format(" (did you mean [{}]?)", near);
    throw ConfigError(fmt::format("{}: unknown section [{}]{}; sections: {}", at, section, hint,
                                  joined(configSections())));
  }
  if (section.empty() && isSection(key))
    throw ConfigError(
        fmt::format("{}: '{}' must be a table: [{}] followed by its keys", at, key, key));
  std::string hint;
  if (auto near = closestKey(key); !near.empty()) hint = fmt::format(" (did you mean '{}'?)", near);
  throw ConfigError(
      fmt::format("{}: unknown key '{}'{}; `kerf config` lists every key", at, key, hint));
}

void flattenInto(const toml::table& table, const std::string& prefix,
                 std::vector<std::pair<std::string, const toml::node*>>& out,
                 std::vector<toml::source_position>& positions) {
  for (auto&& [k, v] : table) {
    std::string full = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (auto* sub = v.as_table(); sub && !findSpec(full)) {  // a key's value stays a leaf
      flattenInto(*sub, full, out, positions);
    } else {
      out.emplace_back(std::move(full), &v);
      positions.push_back(k.source().begin);
    }
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------

const std::vector<std::string>& allowedGrits() {
  // The grits whose size data geom/ has (FEPA 42-2 micrograins), coarse to fine.
  static const std::vector<std::string> grits = [] {
    std::vector<std::string> v;
    for (const auto& g : geom::knownGrits()) v.push_back(g.name);
    return v;
  }();
  return grits;
}

const std::vector<std::string>& allowedShapes() {
  static const std::vector<std::string> shapes = {"normal", "prolate", "oblate", "mixture"};
  return shapes;
}

const std::vector<KeyInfo>& configKeys() {
  static const std::vector<KeyInfo> infos = [] {
    std::vector<KeyInfo> v;
    for (const auto& s : registry())
      v.push_back({std::string(s.key), s.type(), std::string(s.unit), std::string(s.meaning),
                   allowedText(s, false)});
    return v;
  }();
  return infos;
}

const std::vector<std::string>& configSections() {
  static const std::vector<std::string> sections = [] {
    std::vector<std::string> v;
    for (const auto& s : registry()) {
      const std::string sec(sectionOf(s.key));
      if (!sec.empty() && std::find(v.begin(), v.end(), sec) == v.end()) v.push_back(sec);
    }
    return v;
  }();
  return sections;
}

std::vector<TomlLeaf> flattenToml(const toml::table& table) {
  std::vector<std::pair<std::string, const toml::node*>> leaves;
  std::vector<toml::source_position> positions;
  flattenInto(table, "", leaves, positions);
  std::vector<std::size_t> order(leaves.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  // File order, not toml++'s sorted-key order: errors come in reading order and the
  // first [vary] key is the slowest.
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return std::pair(positions[a].line, positions[a].column) <
           std::pair(positions[b].line, positions[b].column);
  });
  std::vector<TomlLeaf> out;
  for (const std::size_t i : order) {
    toml::source_region r;
    r.begin = positions[i];
    r.path = leaves[i].second->source().path;
    out.push_back({leaves[i].first, leaves[i].second, r});
  }
  return out;
}

std::string keyLocation(std::string_view source, const toml::source_region& region) {
  return where(source, region);
}

std::string closestName(std::string_view typed, const std::vector<std::string>& candidates) {
  return closest(typed, candidates);
}

std::string closestKey(std::string_view key) {
  std::vector<std::string> all;
  for (const auto& s : registry()) all.emplace_back(s.key);
  if (std::string near = closest(key, all); !near.empty() || key.find('.') != key.npos) return near;
  // A key without its section ("pressure_MPa" at top level): match the member names.
  std::vector<std::string> members;
  for (const auto& s : registry()) members.emplace_back(s.key.substr(s.key.find('.') + 1));
  const std::string member = closest(key, members);
  for (std::size_t i = 0; i < members.size(); ++i)
    if (!member.empty() && members[i] == member) return all[i];
  return {};
}

void applyValue(Config& config, std::string_view key, const toml::node& value,
                std::string_view source) {
  const std::string at = where(source, value.source());
  const KeySpec* spec = findSpec(key);
  if (!spec) unknownKey(at, key);
  const FieldRef ref = spec->field(config);
  std::visit(
      [&](auto* p) {
        using T = std::remove_pointer_t<decltype(p)>;
        if constexpr (std::is_same_v<T, double>) {
          double v = 0;
          if (auto* f = value.as_floating_point()) {
            v = f->get();
            checkNumber(at, *spec, v, numberText(v));
          } else if (auto* i = value.as_integer()) {
            v = static_cast<double>(i->get());
            checkNumber(at, *spec, v, fmt::format("{}", i->get()));
          } else {
            typeError(at, *spec, "a number", value);
          }
          *p = v;
        } else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, std::uint64_t>) {
          auto* i = value.as_integer();
          if (!i) typeError(at, *spec, "an integer", value);
          const std::int64_t v = i->get();
          checkNumber(at, *spec, static_cast<double>(v), fmt::format("{}", v));
          if constexpr (std::is_same_v<T, int>) {
            if (v > std::numeric_limits<int>::max())
              throw ConfigError(fmt::format("{}: {} = {} is out of range; allowed: at most {}", at,
                                            spec->key, v, std::numeric_limits<int>::max()));
          }
          *p = static_cast<T>(v);
        } else if constexpr (std::is_same_v<T, bool>) {
          auto* b = value.as_boolean();
          if (!b) typeError(at, *spec, "true or false", value);
          *p = b->get();
        } else if constexpr (std::is_same_v<T, std::string>) {
          auto* s = value.as_string();
          if (!s) typeError(at, *spec, "a string", value);
          checkString(at, *spec, s->get());
          *p = s->get();
        } else {  // list of strings
          auto* a = value.as_array();
          if (!a) typeError(at, *spec, "a list of strings", value);
          std::vector<std::string> v;
          for (const auto& e : *a) {
            auto* s = e.as_string();
            if (!s) typeError(where(source, e.source()), *spec, "a list of strings", e);
            v.push_back(s->get());
          }
          *p = std::move(v);
        }
      },
      ref);
}

void applyToml(Config& config, const toml::table& table, std::string_view source) {
  for (const auto& leaf : flattenToml(table)) {
    if (!findSpec(leaf.key)) unknownKey(where(source, leaf.keyRegion), leaf.key);
    applyValue(config, leaf.key, *leaf.value, source);
  }
}

namespace {
toml::table parseTable(std::string_view text, std::string_view source) {
  try {
    return toml::parse(text, std::string_view(source));
  } catch (const toml::parse_error& e) {
    throw ConfigError(fmt::format("{}:{}:{}: TOML syntax error: {}", source, e.source().begin.line,
                                  e.source().begin.column, e.description()));
  }
}
}  // namespace

Config parseConfig(std::string_view toml, std::string_view source) {
  Config config;
  applyToml(config, parseTable(toml, source), source);
  validate(config, source);
  return config;
}

toml::table readToml(const std::filesystem::path& file) {
  const std::string name = file.string();
  std::error_code ec;
  if (!std::filesystem::exists(file, ec))
    throw ConfigError(fmt::format("{}: file not found", name));
  if (std::filesystem::is_directory(file, ec))
    throw ConfigError(fmt::format("{}: is a directory, not a TOML file", name));
  std::string text;
  try {
    text = readFile(file);
  } catch (const std::runtime_error&) {
    throw ConfigError(fmt::format("{}: cannot read the file", name));
  }
  return parseTable(text, name);
}

void applyFile(Config& config, const std::filesystem::path& file) {
  const toml::table table = readToml(file);
  config.name = file.stem().string();  // unless the file names itself (applied below)
  applyToml(config, table, file.string());
}

Config loadConfig(const std::filesystem::path& file) {
  Config config;
  applyFile(config, file);
  validate(config, file.string());
  return config;
}

void applyOverride(Config& config, std::string_view keyEqualsValue) {
  const auto eq = keyEqualsValue.find('=');
  auto trim = [](std::string_view s) {
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
    return s;
  };
  if (eq == std::string_view::npos)
    throw ConfigError(fmt::format(
        "--set: expected KEY=VALUE (e.g. wire.pressure_MPa=0.3), got '{}'", keyEqualsValue));
  const std::string key(trim(keyEqualsValue.substr(0, eq)));
  const std::string_view raw = trim(keyEqualsValue.substr(eq + 1));
  if (key.empty())
    throw ConfigError(fmt::format("--set: missing key before '=' in '{}'", keyEqualsValue));
  if (!findSpec(key)) unknownKey("--set", key);
  // TOML syntax first; what is not a single TOML value is a bare string.
  toml::table parsed;
  bool ok = false;
  try {
    parsed = toml::parse(fmt::format("v = {}\n", raw));
    ok = parsed.size() == 1 && parsed.contains("v");
  } catch (const toml::parse_error&) {
  }
  if (ok) {
    applyValue(config, key, *parsed.get("v"), "--set");
  } else {
    applyValue(config, key, toml::value<std::string>(std::string(raw)), "--set");
  }
}

namespace {
/// The share of a grit's truncated log-normal size distribution (geom::GritDistribution)
/// that lies above `lowerUm`, relative to the whole of it.
double keptShare(const geom::GritDistribution& d, double lowerUm) {
  const auto cdf = [&d](double um) {
    return 0.5 * std::erfc(-std::log(um * 1e-6 / d.median()) / (d.sigmaLn() * std::sqrt(2.0)));
  };
  const double lo = d.lower() * 1e6, hi = d.upper() * 1e6;
  return (cdf(hi) - cdf(std::max(lo, lowerUm))) / (cdf(hi) - cdf(lo));
}

/// A lower truncation of the size distribution (grains.min_diameter_um or
/// grains.debris_min_diameter_um) must leave something to draw from: the size sampler
/// rejects draws below it, so at the grit's ds3 it would spin forever, and just below it
/// nearly so. Allowed: bounds that keep at least kMinKeptShare of the distribution (at most
/// 1000 draws a grain on average).
void checkLowerBound(std::string_view source, std::string_view key, double valueUm,
                     const geom::GritDistribution& d, const std::string& what) {
  constexpr double kMinKeptShare = 1e-3;
  if (valueUm <= 0.0 || keptShare(d, valueUm) >= kMinKeptShare) return;
  // The largest allowed value, by bisection (the kept share falls with the bound).
  double lo = d.lower() * 1e6, hi = d.upper() * 1e6;
  for (int k = 0; k < 100; ++k) {
    const double mid = 0.5 * (lo + hi);
    (keptShare(d, mid) >= kMinKeptShare ? lo : hi) = mid;
  }
  throw ConfigError(fmt::format(
      "{}: {} = {} leaves (almost) no grains to draw: {}'s sizes end at ds3 = {:.3g} um; "
      "allowed: 0 (no truncation) up to {:.3g} um (keeping 0.1 % of the distribution)",
      source, key, numberText(valueUm), what, d.upper() * 1e6, std::floor(lo * 100.0) / 100.0));
}
}  // namespace

void validate(const Config& config, std::string_view source) {
  for (const auto& spec : registry()) checkField(source, spec, config);
  if (const geom::GritSpec* grit = geom::findGrit(config.grains.grit)) {
    const auto& g = config.grains;
    checkLowerBound(source, "grains.min_diameter_um", g.min_diameter_um,
                    geom::GritDistribution(*grit), "grains.grit = " + g.grit);
    checkLowerBound(source, "grains.debris_min_diameter_um", g.debris_min_diameter_um,
                    geom::GritDistribution(*grit, g.debris_d50_ratio),
                    fmt::format("the debris (grains.grit = {} x grains.debris_d50_ratio = {})",
                                g.grit, numberText(g.debris_d50_ratio)));
  }
  const auto& r = config.removal;
  if (!(r.release_force_mN < r.critical_force_mN))
    throw ConfigError(fmt::format(
        "{}: removal.release_force_mN = {} must be below removal.critical_force_mN = {} "
        "(an event starts above the critical force and ends below the release force)",
        source, numberText(r.release_force_mN), numberText(r.critical_force_mN)));
  const auto& p = config.process;
  if (p.window_steps > p.max_steps)
    throw ConfigError(fmt::format(
        "{}: process.window_steps = {} exceeds process.max_steps = {} (the evaluation window "
        "must fit in the run)",
        source, p.window_steps, p.max_steps));
  if (p.min_steps > p.max_steps)
    throw ConfigError(fmt::format("{}: process.min_steps = {} exceeds process.max_steps = {}",
                                  source, p.min_steps, p.max_steps));
  const double period_s = p.period_us * 1e-6;
  if (config.contact.dt_s >= period_s)
    throw ConfigError(fmt::format(
        "{}: contact.dt_s = {} must be below the process period process.period_us = {} us", source,
        numberText(config.contact.dt_s), numberText(p.period_us)));
  // The process refuses what exceeds its bound (the count per step is an int); an explicit
  // time step is checked here already, so `kerf config` and a sweep's cases say so too.
  if (config.contact.dt_s > 0.0 && period_s / config.contact.dt_s > saw::kMaxDemStepsPerPeriod)
    throw ConfigError(fmt::format(
        "{}: contact.dt_s = {} gives {:.3g} DEM steps per process step of process.period_us = {} "
        "us; allowed: at most {:.0e} (a larger contact.dt_s or a shorter process.period_us)",
        source, numberText(config.contact.dt_s), period_s / config.contact.dt_s,
        numberText(p.period_us), saw::kMaxDemStepsPerPeriod));
}

std::string valueText(const Config& config, std::string_view key) {
  const KeySpec* spec = findSpec(key);
  if (!spec) unknownKey("valueText", key);
  return std::visit(
      [](auto* p) -> std::string {
        using T = std::remove_pointer_t<decltype(p)>;
        if constexpr (std::is_same_v<T, double>)
          return numberText(*p);
        else if constexpr (std::is_same_v<T, bool>)
          return *p ? "true" : "false";
        else if constexpr (std::is_same_v<T, std::string>)
          return *p;
        else if constexpr (std::is_same_v<T, std::vector<std::string>>)
          return listText(*p);
        else
          return fmt::format("{}", *p);
      },
      spec->field(const_cast<Config&>(config)));  // read only
}

namespace {
std::vector<std::string> differences(const Config& a, const Config& b, std::string_view bName,
                                     bool withTopLevel) {
  std::vector<std::string> out;
  for (const auto& spec : registry()) {
    if (!withTopLevel && sectionOf(spec.key).empty()) continue;  // name, deviations
    const std::string v = valueText(a, spec.key), d = valueText(b, spec.key);
    if (v != d) out.push_back(fmt::format("{} = {} ({}: {})", spec.key, v, bName, d));
  }
  return out;
}
}  // namespace

std::vector<std::string> differencesFromPaper(const Config& config) {
  return differences(config, Config{}, "paper", false);
}

std::vector<std::string> configDifferences(const Config& a, const Config& b,
                                           std::string_view bLabel) {
  return differences(a, b, bLabel, true);
}

std::string toToml(const Config& config) {
  std::string out =
      "# kerf configuration: every key with its value; comments give the meaning, unit and\n"
      "# allowed values (docs/MODEL.md explains each). Units are in the key names where not SI.\n";
  auto line = [&out](std::string assignment, const KeySpec& spec) {
    constexpr std::size_t kCommentColumn = 40;
    if (assignment.size() < kCommentColumn)
      assignment.resize(kCommentColumn, ' ');
    else
      assignment += "  ";
    std::string unit = spec.unit.empty() ? "" : fmt::format(" [{}]", spec.unit);
    out += fmt::format("{}# {}{}; {}\n", assignment, spec.meaning, unit, allowedText(spec, false));
  };
  std::string_view section;
  for (const auto& spec : registry()) {
    const std::string_view sec = sectionOf(spec.key);
    const std::string_view member = sec.empty() ? spec.key : spec.key.substr(sec.size() + 1);
    if (sec != section) {
      out += fmt::format("\n[{}]\n", sec);
      section = sec;
    }
    std::visit(
        [&](auto* p) {
          using T = std::remove_pointer_t<decltype(p)>;
          if constexpr (std::is_same_v<T, std::vector<std::string>>) {
            // One entry a line: deviations are sentences.
            out += fmt::format("# {}\n", spec.meaning);
            if (p->empty()) {
              out += fmt::format("{} = []\n", member);
            } else {
              out += fmt::format("{} = [\n", member);
              for (const auto& s : *p) out += fmt::format("  {},\n", tomlString(s));
              out += "]\n";
            }
          } else if constexpr (std::is_same_v<T, double>) {
            line(fmt::format("{} = {}", member, tomlFloat(*p)), spec);
          } else if constexpr (std::is_same_v<T, std::string>) {
            line(fmt::format("{} = {}", member, tomlString(*p)), spec);
          } else if constexpr (std::is_same_v<T, bool>) {
            line(fmt::format("{} = {}", member, *p ? "true" : "false"), spec);
          } else {
            line(fmt::format("{} = {}", member, *p), spec);
          }
        },
        spec.field(const_cast<Config&>(config)));  // read only
  }
  return out;
}

}  // namespace kerf::io
