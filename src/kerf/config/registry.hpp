#pragma once
// Internal to config/*.cpp: the key registry (keys.cpp: every key with its field,
// unit, meaning and allowed values) and the text helpers the config code shares
// (text.cpp). Users of the config go through config_toml.hpp.
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "kerf/config/config_toml.hpp"

namespace kerf::config::detail {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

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
  /// "in [0.01, 100]", "> 0", "any finite number".
  std::string text() const;
};

using FieldRef =
    std::variant<double*, int*, std::uint64_t*, bool*, std::string*, std::vector<std::string>*>;

struct KeySpec {
  std::string_view key;  // "section.key" (or "name", "deviations")
  FieldRef (*field)(Config&);
  std::string_view unit;
  std::string_view meaning;
  Range range{};                                           // numeric keys
  const std::vector<std::string>* (*choices)() = nullptr;  // string keys with a fixed set

  KeyType type() const {
    Config scratch;
    return static_cast<KeyType>(field(scratch).index());
  }
};

/// Every key, in the order `kerf config` prints them.
const std::vector<KeySpec>& registry();
/// The key's entry, nullptr when there is none.
const KeySpec* findSpec(std::string_view key);
/// "wire" of "wire.speed_m_s"; "" for the top-level keys.
std::string_view sectionOf(std::string_view key);

// Text helpers (text.cpp).
std::string lower(std::string_view s);
/// Closest of `candidates` by case-insensitive edit distance, "" when none is close.
std::string closest(std::string_view typed, const std::vector<std::string>& candidates);
std::string joined(const std::vector<std::string>& v, std::string_view sep = ", ");
/// TOML basic string with escapes.
std::string tomlString(std::string_view s);
/// Shortest text that reads back as the same double ("0.3", "2e-06", "10").
std::string numberText(double v);
/// The same, but always a TOML float ("10.0", not "10").
std::string tomlFloat(double v);
/// A TOML array of strings.
std::string listText(const std::vector<std::string>& v);

// Per-key checks (checks.cpp); each throws ConfigError naming `at`, the key, the value
// and what is allowed.
/// What a key allows ("in [0.01, 100] m/s"); without the unit where it is printed beside it.
std::string allowedText(const KeySpec& spec, bool withUnit = true);
[[noreturn]] void typeError(std::string_view at, const KeySpec& spec, std::string_view expected,
                            const toml::node& node);
void checkNumber(std::string_view at, const KeySpec& spec, double v, std::string_view text);
void checkString(std::string_view at, const KeySpec& spec, const std::string& v);
/// Checks one field's current value (configs built in code skip applyValue).
void checkField(std::string_view at, const KeySpec& spec, const Config& config);
/// What a TOML node holds, for "expected a number, got string \"fast\"" (config.cpp).
std::string describe(const toml::node& node);

}  // namespace kerf::config::detail
