// Regression: every numeric config key has a lower and an upper bound, each
// bound admits every preset and example study, and a value far beyond it (1e300, 2^31) is
// refused naming the key, the value and the range.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "kerf/config/config_toml.hpp"
#include "kerf/config/presets.hpp"
#include "kerf/config/study_file.hpp"

namespace fs = std::filesystem;
using namespace kerf;
using namespace kerf;
using namespace kerf::config;

namespace {
bool isNumeric(KeyType t) {
  return t == KeyType::Double || t == KeyType::Int || t == KeyType::UInt64;
}

std::string refusal(const std::string& key, const std::string& value) {
  Config c = presetConfig("quick");
  try {
    applyOverride(c, key + "=" + value);
    validate(c, "--set");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return {};
}
}  // namespace

TEST(ConfigRanges, EveryNumericKeyHasALowerAndAnUpperBound) {
  int numeric = 0;
  for (const KeyInfo& k : configKeys()) {
    if (!isNumeric(k.type)) continue;
    ++numeric;
    // Range::text() writes "in [lo, hi]" (or open ends) only when both bounds are finite;
    // "> 0" or ">= 0" would be a key without an upper bound.
    const std::string expected = k.type == KeyType::Double ? "in " : "an integer in ";
    EXPECT_EQ(k.allowed.rfind(expected, 0), 0u) << k.key << ": " << k.allowed;
  }
  EXPECT_GT(numeric, 40);  // the registry has ~50 numeric keys: the loop saw them
}

TEST(ConfigRanges, FarBeyondTheRangeIsRefusedNamingKeyValueAndRange) {
  for (const KeyInfo& k : configKeys()) {
    if (!isNumeric(k.type) || k.key == "grains.seed") continue;  // seed: any 53-bit number
    // A double key gets 1e300; an integer key 2^31 (the integer's own limit is 2^31 - 1).
    const bool isDouble = k.type == KeyType::Double;
    const std::string value = isDouble ? "1e300" : "2147483648";
    const std::string msg = refusal(k.key, value);
    ASSERT_FALSE(msg.empty()) << k.key << " = " << value << " was accepted";
    EXPECT_NE(msg.find(k.key + " = " + (isDouble ? "1e+300" : value)), std::string::npos) << msg;
    EXPECT_NE(msg.find("allowed: " + k.allowed), std::string::npos) << msg;
  }
}

TEST(ConfigRanges, TheIssuesExamplesAreRefused) {
  // The values of the issue: a "stationary" rate of 1.4e148 um/s, a kerf of 5e299 um.
  for (const char* key : {"removal.alpha", "process.max_depth_um", "wire.diameter_um"}) {
    const std::string msg = refusal(key, "1e300");
    EXPECT_NE(msg.find(std::string(key) + " = 1e+300 is out of range; allowed: in ["),
              std::string::npos)
        << msg;
  }
}

TEST(ConfigRanges, EveryPresetAndExampleStudyIsInRange) {
  for (const PresetInfo& p : presets()) EXPECT_NO_THROW(presetConfig(p.name)) << p.name;
  int studies = 0;
  for (const auto& e : fs::directory_iterator(fs::path(KERF_SOURCE_DIR) / "examples")) {
    if (e.path().extension() != ".toml") continue;
    ++studies;
    try {
      const std::vector<StudyCase> cases = expand(loadStudy(e.path()));
      EXPECT_FALSE(cases.empty()) << e.path();
    } catch (const ConfigError& err) {
      ADD_FAILURE() << e.path() << ": " << err.what();
    }
  }
  EXPECT_GE(studies, 12);  // the paper's five studies, each also reduced, and the sawing state
}
