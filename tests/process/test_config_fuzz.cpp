// Config fuzz: every numeric key x {nan, inf, -inf, -1, 0, 1, 1e300, 2^31, a
// string, an array}, on the `tiny` preset with the smallest run the config allows. Either
// bad input (exit 2, the message naming the key) or a run that exits 0 with finite numbers
// in summary.json; never a hang, a crash or a blow-up. The values are first resolved in
// process through config::resolveConfig (the code `kerf run` resolves --set with) and the
// memory estimate; only those that pass are run through the CLI, plus every seventh
// refused one, to check that the CLI refuses them the same way.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "kerf/config/config_toml.hpp"
#include "kerf/config/presets.hpp"
#include "kerf/output/run_files.hpp"
#include "run_helpers.hpp"

namespace fs = std::filesystem;
using namespace kerf;
using namespace kerf::testing;

namespace {

// The smallest run: 2 process steps (window_steps >= 2) of 0.05 us, a few hundred DEM steps.
const std::vector<std::string> kBase{"process.max_steps=2", "process.window_steps=2",
                                     "process.min_steps=0", "process.period_us=0.05",
                                     "output.vtk_every=0"};

/// A JSON value with a non-finite number: nlohmann writes NaN and inf as null.
bool allFinite(const nlohmann::json& j, std::string& where) {
  if (j.is_null()) return false;
  if (j.is_number_float() && !std::isfinite(j.get<double>())) return false;
  if (j.is_object() || j.is_array()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (!allFinite(*it, where)) {
        if (j.is_object()) where = it.key() + (where.empty() ? "" : "." + where);
        return false;
      }
    }
  }
  return true;
}

/// `kerf ARGS` under timeout(1): a hang fails with 124 instead of stopping the suite (600 s
/// is far above the few seconds such a run takes on a loaded core).
CommandResult kerfWithTimeout(const std::string& args) {
  return runShell(noFigures() + "timeout 600 " + KERF_EXE + " " + args);
}

std::string cliArgs(const std::string& set) {
  std::string args = "run --preset tiny --threads 1 --quiet";
  for (const auto& b : kBase) args += " --set " + b;
  // Single quotes: the shell passes the value as it is (brackets, quotes, spaces).
  return args + " --set '" + set + "'";
}
}  // namespace

TEST(ConfigFuzzSlow, EveryNumericKeyIsRefusedNamingItOrRunsToFiniteResults) {
  const std::vector<std::string> values{"nan", "inf",   "-inf",       "-1",  "0",
                                        "1",   "1e300", "2147483648", "abc", "[1, 2]"};
  int refused = 0, ran = 0, cliRefused = 0;
  for (const config::KeyInfo& k : config::configKeys()) {
    if (k.type != config::KeyType::Double && k.type != config::KeyType::Int &&
        k.type != config::KeyType::UInt64)
      continue;
    for (const std::string& value : values) {
      const std::string set = k.key + "=" + value;
      SCOPED_TRACE(set);
      std::vector<std::string> sets = kBase;
      sets.push_back(set);
      std::string error;
      try {
        const Config c = config::resolveConfig(config::ConfigRequest{"tiny", "", sets});
        output::checkRunMemory(c, "kerf run");
      } catch (const config::ConfigError& e) {
        error = e.what();
      }
      const fs::path out = freshDir("cli-fuzz");
      if (!error.empty()) {
        ++refused;
        EXPECT_NE(error.find(k.key), std::string::npos) << error;
        if (refused % 7 != 0) continue;
        // The CLI says the same, with exit 2 and nothing written.
        ++cliRefused;
        const CommandResult r = kerfWithTimeout(cliArgs(set) + " --out " + out.string());
        EXPECT_EQ(r.exitCode, 2) << r.output;
        EXPECT_NE(r.output.find(error), std::string::npos) << r.output;
        EXPECT_FALSE(fs::exists(out));
        continue;
      }
      ++ran;
      const CommandResult r = kerfWithTimeout(cliArgs(set) + " --out " + out.string());
      if (r.exitCode == 2) {  // a set-up the process refuses (e.g. grains that do not fit)
        EXPECT_NE(r.output.find(k.key), std::string::npos) << r.output;
        continue;
      }
      if (r.exitCode != 0) {  // 1: failed (a blow-up), 124: hung, 128+: crashed
        ADD_FAILURE() << "exit " << r.exitCode << ": " << r.output;
        continue;
      }
      const auto summary = nlohmann::json::parse(slurp(out / "summary.json"));
      std::string where;
      EXPECT_TRUE(allFinite(summary, where)) << "summary.json: " << where << " is not finite";
      EXPECT_GE(summary.at("steps").get<int>(), 1);
    }
  }
  // The loops saw the keys: ~50 numeric keys x 10 values, most refused, dozens run.
  EXPECT_GT(refused, 300);
  EXPECT_GT(ran, 20);
  EXPECT_GT(cliRefused, 40);
}
