#pragma once
// What a `kerf run --resume` checks before it restores a run: the
// checkpoint is a file, its config is readable without DIR/config.toml, and a config that
// differs from it is named key by key.
#include <filesystem>
#include <string>
#include <vector>

#include "kerf/saw/config.hpp"

namespace kerf::output {

/// The config that `dir`'s checkpoint was written with, as TOML text (the checkpoint's
/// first item). Throws CheckpointError when the file does not load.
std::string checkpointConfigToml(const std::filesystem::path& dir);

/// The config of the checkpoint's TOML text `savedToml` (read from `file`, which names it
/// in errors) with `sets` (--set KEY=VALUE) on top, validated. Throws config::ConfigError.
Config checkpointConfig(const std::string& savedToml, const std::string& file,
                        const std::vector<std::string>& sets);

/// "key = value (checkpoint: saved)" for every key in which `config` differs from the
/// checkpoint's `savedToml`, compared by value as loadRunCheckpoint() does ("" entries
/// never; an empty list when they agree).
std::vector<std::string> differencesFromCheckpoint(const Config& config,
                                                   const std::string& savedToml);

}  // namespace kerf::output
