// Checks of a config: each key against its range or choices (keys.cpp), then the
// rules that relate keys (validate()).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "kerf/config/registry.hpp"
#include "kerf/geom/grains.hpp"
#include "kerf/saw/process.hpp"

namespace kerf::config {
namespace detail {
namespace {
std::string unitSuffix(const KeySpec& spec) {
  return spec.unit.empty() ? std::string{} : fmt::format(" {}", spec.unit);
}

[[noreturn]] void rangeError(std::string_view at, const KeySpec& spec, std::string_view value);
}  // namespace

/// What a key allows; with the unit for error messages ("> 0 m/s"), without it where the
/// unit is printed beside it.
std::string allowedText(const KeySpec& spec, bool withUnit) {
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

namespace {
[[noreturn]] void rangeError(std::string_view at, const KeySpec& spec, std::string_view value) {
  throw ConfigError(fmt::format("{}: {} = {} is out of range; allowed: {}", at, spec.key, value,
                                allowedText(spec)));
}
}  // namespace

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

}  // namespace detail

using namespace detail;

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

/// An upper truncation of the SiC sizes (grains.max_diameter_um) must lie above the lower
/// bound (grains.min_diameter_um, else the grit's ds94) and keep kMinKeptShare of the
/// distribution between them, for the same reason as below.
void checkUpperBound(std::string_view source, double maxUm, double minUm,
                     const geom::GritDistribution& d, const std::string& what) {
  if (maxUm <= 0.0) return;
  const double lower = std::max(d.lower() * 1e6, minUm);
  // keptShare(d, x): the share of the sizes above x.
  const double kept = maxUm > lower ? keptShare(d, lower) - keptShare(d, maxUm) : 0.0;
  if (kept >= 1e-3) return;
  throw ConfigError(fmt::format(
      "{}: grains.max_diameter_um = {} leaves (almost) no grains to draw: {}'s sizes start at "
      "{:.3g} um (grains.min_diameter_um or the grit's ds94); allowed: 0 (no truncation) or a "
      "value that keeps 0.1 % of the distribution above that",
      source, numberText(maxUm), what, lower));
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
    checkUpperBound(source, g.max_diameter_um, g.min_diameter_um, geom::GritDistribution(*grit),
                    "grains.grit = " + g.grit);
    checkLowerBound(source, "grains.debris_min_diameter_um", g.debris_min_diameter_um,
                    geom::GritDistribution(*grit, g.debris_d50_ratio),
                    fmt::format("the debris (grains.grit = {} x grains.debris_d50_ratio = {})",
                                g.grit, numberText(g.debris_d50_ratio)));
  }
  if (const double wf = config.contact.wire_friction; wf < 0.0 && wf != -1.0)
    throw ConfigError(fmt::format(
        "{}: contact.wire_friction = {}: allowed are -1 (the same as contact.friction) or a "
        "coefficient in [0, 10]",
        source, numberText(wf)));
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

}  // namespace kerf::config
