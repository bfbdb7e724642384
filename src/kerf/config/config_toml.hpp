#pragma once
// TOML <-> kerf::Config (the keys of MODEL.md 1-10): one table-driven registry of every key with
// its type, unit, meaning and allowed values, so that loading, --set overrides, printing
// (`kerf config`, a run's config.toml) and validation cannot drift apart.
//
// Layering: a Config starts from the defaults (= the paper's baseline, preset `paper`),
// then a preset / file / [set] table, then --set overrides; validate() runs last because
// some checks relate two keys (removal thresholds, step counts).
#include <toml++/toml.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "kerf/saw/config.hpp"

namespace kerf::config {

/// Bad configuration input. The message names the file (or "--set", a preset, a study
/// case), the key, the value and what is allowed.
struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class KeyType { Double, Int, UInt64, Bool, String, StringList };

/// One configuration key, as documented to users.
struct KeyInfo {
  std::string key;  // "section.key"; the two top-level keys are "name" and "deviations"
  KeyType type;
  std::string unit;     // "" when dimensionless
  std::string meaning;  // one line
  std::string allowed;  // "> 0", "in (0, 1]", "one of F230, ..., F1200", ...
};
/// Every key, in the order toToml prints them.
const std::vector<KeyInfo>& configKeys();
/// The sections, in order: domain, grains, wire, ingot, slurry, contact, removal, process, output.
const std::vector<std::string>& configSections();

/// Reads a TOML file on top of the defaults, then validate(). `name` is the file's stem
/// unless the file sets `name`.
Config loadConfig(const std::filesystem::path& file);
/// Reads and parses a TOML file; ConfigError (naming the file) when it is missing,
/// unreadable or not valid TOML.
toml::table readToml(const std::filesystem::path& file);
/// The most bytes a config or study file may hold (a study of thousands of [[case]]
/// tables is a few MB); a larger one is refused before it fills the memory.
inline constexpr std::size_t kMaxConfigBytes = 16u << 20;
/// Applies a TOML file onto `config` (as applyToml) and sets `name` to the file's stem
/// unless the file sets `name`. No cross-key checks.
void applyFile(Config& config, const std::filesystem::path& file);
/// Parses TOML text on top of the defaults, then validate(); `source` names it in errors.
Config parseConfig(std::string_view toml, std::string_view source);
/// TOML text as a table; ConfigError naming `source`, the line and column on a syntax error.
toml::table parseToml(std::string_view text, std::string_view source);
/// Applies every key of `table` onto `config` (types and per-key ranges checked; no
/// cross-key checks: call validate() once everything is applied). Keys may be written
/// as [section] tables, dotted keys (wire.speed_m_s = 5) or quoted ("wire.speed_m_s" = 5).
void applyToml(Config& config, const toml::table& table, std::string_view source);
/// Applies one value to one key ("wire.pressure_MPa"); `source` names it in errors.
void applyValue(Config& config, std::string_view key, const toml::node& value,
                std::string_view source);
/// Applies "section.key=value" (--set). The value uses TOML syntax, but a value that is
/// not valid TOML is taken as a bare string (grains.grit=F400). No cross-key checks.
void applyOverride(Config& config, std::string_view keyEqualsValue);
/// Checks every key's range and the cross-key rules; throws ConfigError naming `source`.
void validate(const Config& config, std::string_view source = "config");

/// Every key, one a line, each with a comment giving meaning, unit and allowed values;
/// parses back (parseConfig) to an identical Config.
std::string toToml(const Config& config);
/// The value of one key as text: numbers in shortest round-trip form ("0.3", "10"),
/// strings bare, booleans true/false, lists as TOML arrays. Throws ConfigError if unknown.
std::string valueText(const Config& config, std::string_view key);
/// "key = value (paper: default)" for every key (except name and deviations) whose value
/// differs from the defaults, i.e. from the paper's baseline.
std::vector<std::string> differencesFromPaper(const Config& config);
/// "key = value in a (bLabel: value in b)" for every key (name and deviations included)
/// whose value differs between the two configs, in registry order.
std::vector<std::string> configDifferences(const Config& a, const Config& b,
                                           std::string_view bLabel);
/// The same without the top-level keys (name and deviations: a config's label and its
/// notes, not the run): what makes two runs different.
std::vector<std::string> runDifferences(const Config& a, const Config& b, std::string_view bLabel);
/// The known key closest to `key` by edit distance, or "" when none is close.
std::string closestKey(std::string_view key);

/// `candidates` entry closest to `typed` (case-insensitive edit distance), "" if none is close.
std::string closestName(std::string_view typed, const std::vector<std::string>& candidates);

/// A leaf of a TOML table: "a.b" for [a] b = ..., a.b = ... or "a.b" = ...
struct TomlLeaf {
  std::string key;
  const toml::node* value;
  toml::source_region keyRegion;
};
/// Every non-table entry of `table`, nested tables joined with '.', in file order.
std::vector<TomlLeaf> flattenToml(const toml::table& table);
/// "file.toml:12" when `region` knows its line, else `source`.
std::string keyLocation(std::string_view source, const toml::source_region& region);

/// The grit names grains.grit accepts (MODEL.md 5), coarse to fine.
const std::vector<std::string>& allowedGrits();
/// The values grains.shape accepts: normal, prolate, oblate, mixture.
const std::vector<std::string>& allowedShapes();

}  // namespace kerf::config
