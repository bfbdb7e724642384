#include "kerf/io/run_resume.hpp"

#include "kerf/io/checkpoint.hpp"
#include "kerf/io/config.hpp"
#include "kerf/io/run_output.hpp"

namespace kerf::io {

std::string checkpointConfigToml(const std::filesystem::path& dir) {
  ArchiveReader r = loadCheckpoint(dir / kCheckpointFile);
  r.expectTag("kerf-run");
  std::string toml;
  r.get(toml);
  return toml;
}

std::vector<std::string> differencesFromCheckpoint(const Config& config,
                                                   const std::string& savedToml) {
  Config saved;
  try {
    saved = parseConfig(savedToml, "the checkpoint's config");
  } catch (const ConfigError& e) {
    throw CheckpointError(e.what());
  }
  // The loader compares the rendered TOML (every key, name and deviations included).
  if (toToml(saved) == toToml(config)) return {};
  return configDifferences(config, saved, "checkpoint");
}

}  // namespace kerf::io
