// A run's checkpoint holds the config it was written with; `kerf run --resume` refuses a
// different one. The comparison is by value: comments (the meanings and allowed values
// that `kerf config` prints, which the documentation may reword) do not make a saved run
// unresumable, while a changed value still does.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>

#include "kerf/config/config_toml.hpp"
#include "kerf/config/presets.hpp"
#include "kerf/output/checkpoint.hpp"
#include "kerf/output/run_files.hpp"
#include "process/run_helpers.hpp"

namespace kerf::config {
namespace {

namespace fs = std::filesystem;

/// Writes DIR/checkpoint.kerf as RunOutput::writeCheckpoint does, at step 0, but with
/// `configText` as the stored config.
void writeCheckpointWithConfigText(const fs::path& dir, saw::SawingProcess& process,
                                   const std::string& configText) {
  output::ArchiveWriter w;
  w.putTag("kerf-run");
  w.put(configText);
  const int step = 0;
  w.put(step);
  output::ArchiveSaver s{w};
  process.serialize(s);
  output::saveCheckpoint(dir / output::kCheckpointFile, w);
}

/// `toml` with every comment replaced by another text (no '#' occurs inside a string of
/// the tiny preset's config, so the first '#' of a line starts its comment).
std::string withOtherComments(const std::string& toml) {
  std::istringstream in(toml);
  std::string line, out;
  while (std::getline(in, line)) {
    const auto hash = line.find('#');
    if (hash != std::string::npos) line = line.substr(0, hash) + "# worded by an older kerf";
    out += line + '\n';
  }
  return out;
}

TEST(RunCheckpoint, ConfigIsComparedByValueNotByItsComments) {
  const Config config = presetConfig("tiny");
  const fs::path dir = ::kerf::testing::freshDir("checkpoint_config");
  fs::create_directories(dir);
  saw::SawingProcess saved(config);

  const std::string reworded = withOtherComments(toToml(config));
  ASSERT_NE(reworded, toToml(config));  // the text differs, the values do not
  writeCheckpointWithConfigText(dir, saved, reworded);
  saw::SawingProcess resumed(config);
  EXPECT_EQ(output::loadRunCheckpoint(dir, resumed), 0);

  Config other = config;
  other.removal.critical_force_mN = 0.2;  // a value, not a comment
  writeCheckpointWithConfigText(dir, saved, toToml(other));
  saw::SawingProcess refused(config);
  EXPECT_THROW(output::loadRunCheckpoint(dir, refused), output::CheckpointError);
}

}  // namespace
}  // namespace kerf::config
