// Reading and writing configs (the keys of MODEL.md 1-10): TOML files, --set overrides, `kerf
// config`'s text, comparisons. The key registry is in keys.cpp, the checks in
// checks.cpp.
#include "kerf/config/config_toml.hpp"

#include <fmt/format.h>
#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <variant>

#include "kerf/config/registry.hpp"
#include "kerf/platform/files.hpp"

namespace kerf::config {
using namespace detail;

namespace detail {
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
}  // namespace detail

namespace {

bool isSection(std::string_view name) {
  const auto& s = configSections();
  return std::find(s.begin(), s.end(), name) != s.end();
}

/// "file.toml:12" when the node knows its line, else just the source.
std::string where(std::string_view source, const toml::source_region& region) {
  if (region.begin.line > 0 && region.path) return fmt::format("{}:{}", source, region.begin.line);
  return std::string(source);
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

toml::table parseToml(std::string_view text, std::string_view source) {
  try {
    return toml::parse(text, std::string_view(source));
  } catch (const toml::parse_error& e) {
    throw ConfigError(fmt::format("{}:{}:{}: TOML syntax error: {}", source, e.source().begin.line,
                                  e.source().begin.column, e.description()));
  }
}

Config parseConfig(std::string_view toml, std::string_view source) {
  Config config;
  applyToml(config, parseToml(toml, source), source);
  validate(config, source);
  return config;
}

toml::table readToml(const std::filesystem::path& file) {
  const std::string name = file.string();
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) {
    const int err = errno;
    struct stat link {};
    if (err == ELOOP)
      throw ConfigError(fmt::format("{}: a loop of symbolic links (it names no file)", name));
    if (err == ENOENT && ::lstat(file.c_str(), &link) == 0)
      throw ConfigError(fmt::format("{}: a symbolic link to a file that does not exist", name));
    if (err == ENOENT || err == ENOTDIR) throw ConfigError(fmt::format("{}: file not found", name));
    throw ConfigError(fmt::format("{}: cannot read the file: {}", name, std::strerror(err)));
  }
  if (S_ISDIR(st.st_mode))
    throw ConfigError(fmt::format("{}: is a directory, not a TOML file", name));
  std::string text;
  try {
    text = platform::readFile(file, kMaxConfigBytes);
  } catch (const platform::FileTooLarge&) {
    throw ConfigError(fmt::format(
        "{}: more than {} MB; a config or study file is a few kB (is it the right file?)", name,
        kMaxConfigBytes >> 20));
  } catch (const std::runtime_error&) {
    throw ConfigError(fmt::format("{}: cannot read the file", name));
  }
  return parseToml(text, name);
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

std::vector<std::string> runDifferences(const Config& a, const Config& b, std::string_view bLabel) {
  return differences(a, b, bLabel, false);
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

}  // namespace kerf::config
