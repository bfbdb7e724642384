#include "kerf/output/resume_checks.hpp"

#include "kerf/config/config_toml.hpp"
#include "kerf/output/checkpoint.hpp"
#include "kerf/output/run_files.hpp"

namespace kerf::output {

std::string checkpointConfigToml(const std::filesystem::path& dir) {
  ArchiveReader r = loadCheckpoint(dir / kCheckpointFile);
  r.expectTag("kerf-run");
  std::string toml;
  r.get(toml);
  return toml;
}

Config checkpointConfig(const std::string& savedToml, const std::string& file,
                        const std::vector<std::string>& sets) {
  Config config = config::parseConfig(savedToml, file);
  for (const auto& set : sets) config::applyOverride(config, set);
  config::validate(config, file + (sets.empty() ? "" : " + --set"));
  return config;
}

std::vector<std::string> differencesFromCheckpoint(const Config& config,
                                                   const std::string& savedToml) {
  Config saved;
  try {
    saved = config::parseConfig(savedToml, "the checkpoint's config");
  } catch (const config::ConfigError& e) {
    throw CheckpointError(e.what());
  }
  // The loader compares the rendered TOML (every key, name and deviations included).
  if (config::toToml(saved) == config::toToml(config)) return {};
  return config::configDifferences(config, saved, "checkpoint");
}

}  // namespace kerf::output
