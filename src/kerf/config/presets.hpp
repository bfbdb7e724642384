#pragma once
// Named configurations embedded in kerf: `paper` (the paper's baseline), `quick`
// (the embedded default, a reduced model) and `tiny` (tests). Each is TOML text applied on
// top of the defaults and lists its deviations from the paper.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "kerf/config/config_toml.hpp"

namespace kerf::config {

struct PresetInfo {
  std::string name;
  std::string description;  // one line
};

/// The presets, in the order `kerf presets` lists them.
std::vector<PresetInfo> presets();
/// The preset's config (validated, name = the preset's name); throws ConfigError listing
/// the known names when `name` is not one.
Config presetConfig(std::string_view name);
/// The preset that `kerf run` / `kerf config` use when given neither preset nor file.
inline constexpr std::string_view kDefaultPreset = "quick";
bool isPreset(std::string_view name);

/// What a command line asks for: `[--preset NAME] [CONFIG.toml] [--set K=V]...`.
struct ConfigRequest {
  std::string preset;                  // "" = none
  std::filesystem::path file;          // "" = none
  std::vector<std::string> overrides;  // "section.key=value", applied in order
};
/// Resolves a request: the file on top of its base preset (a top-level `base = "NAME"` in
/// the file, or --preset, which must then agree, or else kDefaultPreset), the name from the
/// file (its stem unless it sets `name`); then the overrides, then validate(). `from`, when
/// given, receives what the config was built from ("preset 'quick' + mine.toml + --set").
Config resolveConfig(const ConfigRequest& request, std::string* from = nullptr);

}  // namespace kerf::config
