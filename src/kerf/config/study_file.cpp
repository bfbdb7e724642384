// Study files for `kerf sweep`: parsing and expansion into cases.
#include "kerf/config/study_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <set>

#include "kerf/config/presets.hpp"

namespace kerf::config {
namespace {

const std::vector<std::string>& topLevelKeys() {
  static const std::vector<std::string> keys = {"base", "seeds", "set", "vary", "case", "plot"};
  return keys;
}

std::string at(const std::string& file, const toml::node& node) {
  return keyLocation(file, node.source());
}

StudyValue toStudyValue(const std::string& file, const std::string& key, const toml::node& node) {
  if (auto* b = node.as_boolean()) return b->get();
  if (auto* i = node.as_integer()) return i->get();
  if (auto* f = node.as_floating_point()) return f->get();
  if (auto* s = node.as_string()) return s->get();
  throw ConfigError(fmt::format("{}: {}: expected a number, string or boolean, got {}",
                                at(file, node), key,
                                node.is_array() ? "an array" : "a table or date"));
}

toml::value<std::string> asNode(const std::string& s) {
  return toml::value<std::string>(s);
}

/// Applies a study value (the node itself is gone after parsing).
void applyStudyValue(Config& config, const StudySetting& s, std::string_view source) {
  std::visit(
      [&](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, std::string>)
          applyValue(config, s.key, asNode(v), source);
        else
          applyValue(config, s.key, toml::value<T>(v), source);
      },
      s.value);
}

/// A key of [set], [vary] or a case: a known config key that a study may set.
void checkStudyKey(const std::string& file, const TomlLeaf& leaf, std::string_view table) {
  const std::string where = keyLocation(file, leaf.keyRegion);
  if (leaf.key == "grains.seed")
    throw ConfigError(fmt::format(
        "{}: [{}] grains.seed: the seeds come from the study's `seeds` list", where, table));
  if (leaf.key == "name" || leaf.key == "deviations")
    throw ConfigError(fmt::format("{}: [{}] {}: cannot be set in a study", where, table, leaf.key));
  const auto& keys = configKeys();
  if (std::any_of(keys.begin(), keys.end(), [&](const KeyInfo& k) { return k.key == leaf.key; }))
    return;
  std::string hint;
  if (auto near = closestKey(leaf.key); !near.empty())
    hint = fmt::format(" (did you mean '{}'?)", near);
  throw ConfigError(fmt::format("{}: [{}] unknown key '{}'{}; `kerf config` lists every key", where,
                                table, leaf.key, hint));
}

std::string sanitize(std::string s) {
  for (auto& ch : s) {
    const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
                    (ch >= '0' && ch <= '9') || ch == '.' || ch == '_' || ch == '-' || ch == '=' ||
                    ch == '+';
    if (!ok) ch = '_';
  }
  return s;
}

const toml::table* tableOrThrow(const std::string& file, const toml::table& root,
                                std::string_view key) {
  const toml::node* n = root.get(key);
  if (!n) return nullptr;
  if (auto* t = n->as_table()) return t;
  throw ConfigError(fmt::format("{}: '{}' must be a table ([{}])", at(file, *n), key, key));
}

}  // namespace

std::string studyValueText(const StudyValue& value) {
  return std::visit(
      [](const auto& v) -> std::string {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, bool>)
          return v ? "true" : "false";
        else if constexpr (std::is_same_v<T, std::string>)
          return v;
        else
          return fmt::format("{}", v);  // shortest round-trip for doubles
      },
      value);
}

const std::vector<std::string>& summaryFields() {
  static const std::vector<std::string> fields = {"sawing_rate_um_s",
                                                  "rate_per_wire_speed",
                                                  "kerf_width_um",
                                                  "crack_width_um",
                                                  "front_mean_rate_um_s",
                                                  "mean_kerf_width_um",
                                                  "kerf_widening_um",
                                                  "window_events",
                                                  "max_event_force_mN",
                                                  "wire_gap_um",
                                                  "window_wire_contact_steps",
                                                  "window_removal_rate_um3_s",
                                                  "run_removal_rate_um3_s",
                                                  "feed_rate_um_s",
                                                  "time_weighted_sawing_rate_um_s",
                                                  "sine_offset_um_s",
                                                  "equivalent_feed_rate_um_s",
                                                  "window_wire_load_share",
                                                  "window_wire_removal_share",
                                                  "front_lag_fraction",
                                                  "window_wire_bearing_steps",
                                                  "steps",
                                                  "grains_lost",
                                                  "wall_time_s"};
  return fields;
}

const std::vector<std::string>& defaultPlotResults() {
  static const std::vector<std::string> r = {"rate_per_wire_speed", "kerf_width_um",
                                             "crack_width_um"};
  return r;
}

std::vector<std::string> Study::variedKeys() const {
  std::vector<std::string> keys;
  auto add = [&keys](const std::string& k) {
    if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
  };
  for (const auto& c : cases)
    for (const auto& s : c) add(s.key);
  for (const auto& [k, values] : vary) add(k);
  return keys;
}

std::size_t Study::points() const {
  std::size_t n = cases.empty() ? 1 : cases.size();
  for (const auto& [k, values] : vary) n *= values.size();
  return n;
}

namespace {

// Only the keys a study has.
void checkTopLevelKeys(const toml::table& root, const std::filesystem::path& path) {
  const std::string file = path.string();
  for (auto&& [k, v] : root) {
    const std::string key(k.str());
    if (std::find(topLevelKeys().begin(), topLevelKeys().end(), key) != topLevelKeys().end())
      continue;
    std::string hint;
    if (auto near = closestName(key, topLevelKeys()); !near.empty())
      hint = fmt::format(" (did you mean '{}'?)", near);
    throw ConfigError(fmt::format("{}: unknown study key '{}'{}; a study has: {}",
                                  keyLocation(file, k.source()), key, hint,
                                  "base, seeds, [set], [vary], [[case]], [plot]"));
  }
}

void readBase(Study& study, const toml::table& root, const std::filesystem::path& path) {
  const std::string file = path.string();
  // base: a preset, else a config file relative to the study file.
  study.base = std::string(kDefaultPreset);
  if (const toml::node* b = root.get("base")) {
    auto* s = b->as_string();
    if (!s)
      throw ConfigError(fmt::format("{}: base: expected a preset name or a config file, got {}",
                                    at(file, *b), b->is_integer() ? "an integer" : "a non-string"));
    study.base = s->get();
  }
  if (isPreset(study.base)) {
    study.baseConfig = presetConfig(study.base);
  } else {
    const std::filesystem::path basePath = path.parent_path() / study.base;
    std::error_code ec;
    if (!std::filesystem::exists(basePath, ec)) {
      std::string names;
      for (const auto& p : presets()) names += (names.empty() ? "" : ", ") + p.name;
      throw ConfigError(
          fmt::format("{}: base = \"{}\" is neither a preset ({}) nor an existing config file ({})",
                      root.get("base") ? at(file, *root.get("base")) : file, study.base, names,
                      basePath.string()));
    }
    // As `kerf run FILE` reads it: on top of the file's own `base` preset, or the default.
    study.baseConfig = resolveConfig(ConfigRequest{"", basePath, {}});
  }
}

void readSeeds(Study& study, const toml::table& root, const std::filesystem::path& path) {
  const std::string file = path.string();
  // seeds
  if (const toml::node* s = root.get("seeds")) {
    std::vector<const toml::node*> items;
    if (auto* a = s->as_array()) {
      for (const auto& e : *a) items.push_back(&e);
    } else {
      items.push_back(s);
    }
    if (items.empty()) throw ConfigError(fmt::format("{}: seeds: the list is empty", at(file, *s)));
    for (const toml::node* e : items) {
      auto* i = e->as_integer();
      if (!i || i->get() < 0 || i->get() > (std::int64_t{1} << 53))
        throw ConfigError(fmt::format(
            "{}: seeds: expected integers in [0, 9007199254740992], got {}", at(file, *e),
            i ? fmt::format("{}", i->get()) : std::string("a non-integer")));
      const auto seed = static_cast<std::uint64_t>(i->get());
      if (std::find(study.seeds.begin(), study.seeds.end(), seed) != study.seeds.end())
        throw ConfigError(fmt::format("{}: seeds: {} appears twice", at(file, *e), seed));
      study.seeds.push_back(seed);
    }
  } else {
    study.seeds.push_back(study.baseConfig.grains.seed);
  }
}

void readSet(Study& study, const toml::table& root, const std::filesystem::path& path,
             std::set<std::string>& fixedKeys) {
  const std::string file = path.string();
  // [set]
  if (const toml::table* t = tableOrThrow(file, root, "set")) {
    for (const auto& leaf : flattenToml(*t)) {
      checkStudyKey(file, leaf, "set");
      applyValue(study.baseConfig, leaf.key, *leaf.value, file);
      study.set.push_back({leaf.key, toStudyValue(file, leaf.key, *leaf.value)});
      fixedKeys.insert(leaf.key);
    }
  }
}

void readVary(Study& study, const toml::table& root, const std::filesystem::path& path,
              const std::set<std::string>& fixedKeys, std::set<std::string>& variedKeys) {
  const std::string file = path.string();
  // [vary]
  if (const toml::table* t = tableOrThrow(file, root, "vary")) {
    for (const auto& leaf : flattenToml(*t)) {
      checkStudyKey(file, leaf, "vary");
      const std::string where = keyLocation(file, leaf.keyRegion);
      if (fixedKeys.count(leaf.key))
        throw ConfigError(
            fmt::format("{}: [vary] {} is also fixed in [set]; keep one", where, leaf.key));
      auto* a = leaf.value->as_array();
      if (!a || a->empty())
        throw ConfigError(
            fmt::format("{}: [vary] {}: expected a non-empty list of values", where, leaf.key));
      std::vector<StudyValue> values;
      for (const auto& e : *a) {
        Config scratch = study.baseConfig;
        applyValue(scratch, leaf.key, e, file);  // type and range, with the line
        StudyValue v = toStudyValue(file, leaf.key, e);
        if (std::find(values.begin(), values.end(), v) != values.end())
          throw ConfigError(fmt::format("{}: [vary] {}: the value {} appears twice", at(file, e),
                                        leaf.key, studyValueText(v)));
        values.push_back(std::move(v));
      }
      study.vary.emplace_back(leaf.key, std::move(values));
      variedKeys.insert(leaf.key);
    }
  }
}

void readCases(Study& study, const toml::table& root, const std::filesystem::path& path,
               const std::set<std::string>& fixedKeys, const std::set<std::string>& variedKeys) {
  const std::string file = path.string();
  // [[case]]
  if (const toml::node* c = root.get("case")) {
    auto* arr = c->as_array();
    if (!arr || !arr->is_array_of_tables())
      throw ConfigError(
          fmt::format("{}: 'case' must be an array of tables ([[case]] sections)", at(file, *c)));
    std::vector<std::vector<std::string>> seen;  // each [[case]]'s settings, sorted
    for (const auto& e : *arr) {
      std::vector<StudySetting> settings;
      for (const auto& leaf : flattenToml(*e.as_table())) {
        checkStudyKey(file, leaf, "case");
        const std::string where = keyLocation(file, leaf.keyRegion);
        if (fixedKeys.count(leaf.key) || variedKeys.count(leaf.key))
          throw ConfigError(fmt::format("{}: [[case]] {} is also in [{}]; keep one", where,
                                        leaf.key, fixedKeys.count(leaf.key) ? "set" : "vary"));
        Config scratch = study.baseConfig;
        applyValue(scratch, leaf.key, *leaf.value, file);
        settings.push_back({leaf.key, toStudyValue(file, leaf.key, *leaf.value)});
      }
      // As a repeated [vary] value or seed: the same case twice would run twice and give two
      // rows of one point in sweep_mean.csv.
      std::vector<std::string> text;
      for (const auto& st : settings) text.push_back(st.key + "=" + studyValueText(st.value));
      std::sort(text.begin(), text.end());
      if (const auto same = std::find(seen.begin(), seen.end(), text); same != seen.end()) {
        std::string list;
        for (const auto& t : text) list += (list.empty() ? "" : ", ") + t;
        throw ConfigError(fmt::format(
            "{}: [[case]] {} is the same as [[case]] {} ({}); each case must differ", at(file, e),
            seen.size() + 1, same - seen.begin() + 1, list.empty() ? "no settings" : list));
      }
      seen.push_back(std::move(text));
      study.cases.push_back(std::move(settings));
    }
  }
}

void checkCaseCount(const Study& study, const std::filesystem::path& path) {
  const std::string file = path.string();
  // The number of cases, counted in floating point so that it cannot wrap around (a
  // 256^8 grid was "0 of 0 cases"): far above any study one can run, and small enough
  // that expanding it (a resolved config each) fits in memory.
  constexpr double kMaxCases = 100000;
  double caseCount = static_cast<double>(study.seeds.size()) *
                     static_cast<double>(std::max<std::size_t>(1, study.cases.size()));
  std::string product = fmt::format("{} seed(s) x {} [[case]]", study.seeds.size(),
                                    std::max<std::size_t>(1, study.cases.size()));
  for (const auto& [key, values] : study.vary) {
    caseCount *= static_cast<double>(values.size());
    product += fmt::format(" x {} ({})", values.size(), key);
  }
  if (caseCount > kMaxCases)
    throw ConfigError(fmt::format("{}: the study has {:.6g} cases ({}); allowed: at most {:.0f}",
                                  file, caseCount, product, kMaxCases));
}

// [plot] x or curves: a varied key (or "" for none).
std::string plotKey(const std::string& key, const toml::node& v, const std::string& where,
                    const std::vector<std::string>& varied) {
  auto* s = v.as_string();
  if (!s) throw ConfigError(fmt::format("{}: [plot] {}: expected a key name string", where, key));
  const std::string name = s->get();
  if (!name.empty() && std::find(varied.begin(), varied.end(), name) == varied.end())
    throw ConfigError(fmt::format(
        "{}: [plot] {} = \"{}\" is not a varied key; varied: {}", where, key, name,
        varied.empty() ? std::string("none") : [&] {
          std::string j;
          for (const auto& x : varied) j += (j.empty() ? "" : ", ") + x;
          return j;
        }()));
  return name;
}

// [plot] results: summary fields, each a figure.
std::vector<std::string> plotResults(const std::string& file, const toml::node& v,
                                     const std::string& where) {
  std::vector<std::string> results;
  auto* a = v.as_array();
  if (!a || a->empty())
    throw ConfigError(fmt::format("{}: [plot] results: expected a non-empty list", where));
  for (const auto& e : *a) {
    auto* s = e.as_string();
    const std::string name = s ? s->get() : std::string("(not a string)");
    const auto& fields = summaryFields();
    if (std::find(fields.begin(), fields.end(), name) == fields.end()) {
      std::string hint, all;
      if (auto near = closestName(name, fields); !near.empty())
        hint = fmt::format(" (did you mean '{}'?)", near);
      for (const auto& f : fields) all += (all.empty() ? "" : ", ") + f;
      throw ConfigError(fmt::format("{}: [plot] results: unknown result '{}'{}; known: {}",
                                    at(file, e), name, hint, all));
    }
    results.push_back(name);
  }
  return results;
}

void readPlot(Study& study, const toml::table& root, const std::filesystem::path& path) {
  const std::string file = path.string();
  // [plot]
  const std::vector<std::string> varied = study.variedKeys();
  study.plot.x = varied.size() > 0 ? varied[0] : "";
  study.plot.curves = varied.size() > 1 ? varied[1] : "";
  study.plot.results = defaultPlotResults();
  if (const toml::table* t = tableOrThrow(file, root, "plot")) {
    static const std::vector<std::string> plotKeys = {"x", "curves", "results"};
    bool curvesGiven = false;
    for (auto&& [k, v] : *t) {
      const std::string key(k.str());
      const std::string where = keyLocation(file, k.source());
      if (key == "x" || key == "curves") {
        (key == "x" ? study.plot.x : study.plot.curves) = plotKey(key, v, where, varied);
        curvesGiven = curvesGiven || key == "curves";
      } else if (key == "results") {
        study.plot.results = plotResults(file, v, where);
      } else {
        std::string hint;
        if (auto near = closestName(key, plotKeys); !near.empty())
          hint = fmt::format(" (did you mean '{}'?)", near);
        throw ConfigError(fmt::format("{}: unknown [plot] key '{}'{}; known: x, curves, results",
                                      where, key, hint));
      }
    }
    // curves defaults to the other varied key, never to x itself.
    if (!curvesGiven) {
      study.plot.curves.clear();
      for (const auto& k : varied)
        if (k != study.plot.x) {
          study.plot.curves = k;
          break;
        }
    }
    if (!study.plot.curves.empty() && study.plot.curves == study.plot.x)
      throw ConfigError(
          fmt::format("{}: [plot] curves must differ from x ('{}')", file, study.plot.x));
  }
}

Study studyFromTable(const toml::table& root, const std::filesystem::path& path) {
  Study study;
  study.file = path;
  study.name = path.stem().string();
  checkTopLevelKeys(root, path);
  readBase(study, root, path);
  readSeeds(study, root, path);
  std::set<std::string> fixedKeys, variedKeys;
  readSet(study, root, path, fixedKeys);
  readVary(study, root, path, fixedKeys, variedKeys);
  readCases(study, root, path, fixedKeys, variedKeys);
  checkCaseCount(study, path);
  readPlot(study, root, path);
  return study;
}

}  // namespace

Study parseStudy(std::string_view text, const std::filesystem::path& path) {
  const std::string file = path.string();
  toml::table root;
  try {
    root = toml::parse(text, std::string_view(file));
  } catch (const toml::parse_error& e) {
    throw ConfigError(fmt::format("{}:{}:{}: TOML syntax error: {}", file, e.source().begin.line,
                                  e.source().begin.column, e.description()));
  }
  return studyFromTable(root, path);
}

Study loadStudy(const std::filesystem::path& file) {
  return studyFromTable(readToml(file), file);
}

namespace {
std::vector<StudyCase> expandImpl(const Study& study, bool tolerant) {
  const std::vector<std::string> varied = study.variedKeys();
  const std::vector<std::vector<StudySetting>> cases =
      study.cases.empty() ? std::vector<std::vector<StudySetting>>(1) : study.cases;
  std::size_t gridSize = 1;
  for (const auto& [k, values] : study.vary) gridSize *= values.size();

  std::vector<StudyCase> out;
  std::set<std::string> ids;
  int point = 0;
  for (const auto& explicitCase : cases) {
    for (std::size_t g = 0; g < gridSize; ++g, ++point) {
      // Odometer: the last [vary] key changes fastest.
      std::vector<StudySetting> settings = explicitCase;
      std::vector<std::size_t> digit(study.vary.size());
      std::size_t rest = g;
      for (std::size_t k = study.vary.size(); k-- > 0;) {
        digit[k] = rest % study.vary[k].second.size();
        rest /= study.vary[k].second.size();
      }
      for (std::size_t k = 0; k < study.vary.size(); ++k)
        settings.push_back({study.vary[k].first, study.vary[k].second[digit[k]]});

      std::vector<std::string> overrides;
      std::string stem = fmt::format("c{:03}", point);
      for (const auto& s : settings) {
        overrides.push_back(fmt::format("{}={}", s.key, studyValueText(s.value)));
        stem += "-" + overrides.back();
      }
      for (const std::uint64_t seed : study.seeds) {
        StudyCase c;
        c.index = static_cast<int>(out.size());
        c.point = point;
        c.id = sanitize(fmt::format("{}-s{}", stem, seed));
        c.overrides = overrides;
        c.seed = seed;
        const std::string source = fmt::format("{}: case {}", study.file.string(), c.id);
        if (!ids.insert(c.id).second)
          throw ConfigError(fmt::format("{}: the same case appears twice", source));
        c.config = study.baseConfig;
        c.config.grains.seed = seed;
        c.config.name = fmt::format("{}-{}", study.name, c.id);
        try {
          for (const auto& s : settings) applyStudyValue(c.config, s, source);
          validate(c.config, source);
        } catch (const ConfigError& e) {
          if (!tolerant) throw;
          c.error = e.what();
        }
        for (const auto& k : varied) c.values.push_back(valueText(c.config, k));
        out.push_back(std::move(c));
      }
    }
  }
  return out;
}

}  // namespace

std::vector<StudyCase> expand(const Study& study) {
  return expandImpl(study, false);
}
std::vector<StudyCase> expandAll(const Study& study) {
  return expandImpl(study, true);
}

}  // namespace kerf::config
