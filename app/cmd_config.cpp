// `kerf config` prints the fully resolved config; `kerf presets` lists the presets.
#include <fmt/format.h>

#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "kerf/config/config_toml.hpp"
#include "kerf/config/presets.hpp"

namespace kerf::app {
namespace {

void setupConfig(CLI::App& root, int* code) {
  auto request = std::make_shared<config::ConfigRequest>();
  auto file = std::make_shared<std::string>();
  CLI::App* cmd = root.add_subcommand(
      "config",
      "Print the fully resolved config: every key with its value, unit, meaning and allowed "
      "values (TOML; save it, edit it, run it)");
  cmd->add_option("--preset", request->preset,
                  fmt::format("start from this preset (see `kerf presets`); default: {} when no "
                              "CONFIG is given",
                              config::kDefaultPreset));
  cmd->add_option("config", *file,
                  fmt::format("a config file (TOML), applied on top of its base preset (a "
                              "`base = \"NAME\"` line in it, or --preset, default {})",
                              config::kDefaultPreset))
      ->type_name("CONFIG.toml");
  cmd->add_option("--set", request->overrides,
                  "override one key, e.g. --set wire.pressure_MPa=0.3 (repeatable)")
      ->type_name("KEY=VALUE")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd->callback([request, file, code] {
    try {
      request->file = *file;
      fmt::print("{}", config::toToml(config::resolveConfig(*request)));
      *code = kOk;
    } catch (const config::ConfigError& e) {
      throw BadInput(e.what());
    }
  });
}

void setupPresets(CLI::App& root, int* code) {
  CLI::App* cmd = root.add_subcommand("presets", "List the built-in presets, one line each");
  cmd->callback([code] {
    std::size_t width = 0;
    for (const auto& p : config::presets()) width = std::max(width, p.name.size());
    for (const auto& p : config::presets())
      fmt::print("{:<{}}  {}{}\n", p.name, width, p.description,
                 p.name == config::kDefaultPreset ? " (default)" : "");
    *code = kOk;
  });
}

}  // namespace

KERF_REGISTER_COMMAND(30, setupConfig);
KERF_REGISTER_COMMAND(31, setupPresets);

}  // namespace kerf::app
