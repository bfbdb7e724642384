// `kerf config` and `kerf presets` run as a user runs them: output, messages, exit codes.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "common/kerf_cli.hpp"
#include "config/config_compare.hpp"
#include "kerf/config/config_toml.hpp"
#include "kerf/config/presets.hpp"

namespace kerf::config {
namespace {

using Result = ::kerf::testing::CliResult;
std::filesystem::path workDir() {
  return ::kerf::testing::processDir("config_cmd");
}
Result kerf(const std::string& args) {
  return ::kerf::testing::runKerfCli(args);
}

TEST(ConfigCommand, PrintsEveryPresetSoThatItParsesBack) {
  for (const auto& p : presets()) {
    const Result r = kerf("config --preset " + p.name);
    ASSERT_EQ(r.code, 0) << r.err;
    SCOPED_TRACE(p.name);
    test::expectSameConfig(parseConfig(r.out, "stdout"), presetConfig(p.name));
    EXPECT_NE(r.out.find("pressure_MPa = 0.1"), std::string::npos);
    EXPECT_NE(r.out.find("[MPa]"), std::string::npos);  // units in the comments
  }
  // No arguments: the embedded default.
  const Result dflt = kerf("config");
  ASSERT_EQ(dflt.code, 0) << dflt.err;
  EXPECT_EQ(dflt.out, toToml(presetConfig(kDefaultPreset)));
}

TEST(ConfigCommand, FileAndOverridesLayerOnThePreset) {
  const auto file = workDir() / "mine.toml";
  std::ofstream(file) << "[wire]\npressure_MPa = 0.5\n";
  const Result r = kerf("config --preset tiny '" + file.string() +
                        "' --set wire.speed_m_s=15 --set grains.grit=F400");
  ASSERT_EQ(r.code, 0) << r.err;
  const Config c = parseConfig(r.out, "stdout");
  EXPECT_EQ(c.name, "mine");
  EXPECT_EQ(c.domain.length_mm, presetConfig("tiny").domain.length_mm);  // from the preset
  EXPECT_EQ(c.wire.pressure_MPa, 0.5);
  EXPECT_EQ(c.wire.speed_m_s, 15.0);
  EXPECT_EQ(c.grains.grit, "F400");
}

TEST(ConfigCommand, AFileAloneStartsFromTheDocumentedDefaultOrItsBase) {
  // Regression: a file without --preset started from the paper's defaults while
  // `kerf run --help` says the quick preset is the default (the README's example config
  // then ran the full paper model). It starts from quick, or from the preset its `base`
  // line names; `kerf run` says in its first line which.
  const auto file = workDir() / "example.toml";
  std::ofstream(file) << "[wire]\npressure_MPa = 0.3\nspeed_m_s = 10\n";
  const Result r = kerf("config '" + file.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const Config c = parseConfig(r.out, "stdout");
  EXPECT_EQ(c.domain.length_mm, presetConfig("quick").domain.length_mm);
  EXPECT_EQ(c.grains.count, presetConfig("quick").grains.count);
  EXPECT_EQ(c.wire.pressure_MPa, 0.3);

  const auto based = workDir() / "based.toml";
  std::ofstream(based) << "base = \"tiny\"\n[process]\nmax_steps = 2\nwindow_steps = 2\n"
                          "period_us = 0.5\n[output]\nvtk_every = 0\n";
  const Result t = kerf("config '" + based.string() + "'");
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_EQ(parseConfig(t.out, "stdout").domain.length_mm, presetConfig("tiny").domain.length_mm);
  const auto out = workDir() / "based-run";
  std::filesystem::remove_all(out);
  const Result run = kerf("run '" + based.string() + "' --threads 1 --out '" + out.string() + "'");
  ASSERT_EQ(run.code, 0) << run.err;
  const std::string first = run.err.substr(0, run.err.find('\n'));
  EXPECT_NE(first.find("from preset 'tiny' + " + based.string()), std::string::npos) << first;
  std::filesystem::remove_all(out);
}

TEST(ConfigCommand, BadInputExitsWithTwoAndSaysWhy) {
  struct Case {
    std::string args;
    std::string expected;
  };
  const auto dir = workDir();
  std::ofstream(dir / "slow.toml") << "[wire]\nspeed_m_s = 0\n";
  const Case cases[] = {
      {"config --set wire.presure_MPa=1", "did you mean 'wire.pressure_MPa'?"},
      {"config --set wire.speed_m_s=fast", "expected a number, got string \"fast\""},
      {"config --set removal.release_force_mN=9", "must be below removal.critical_force_mN"},
      {"config --preset nope", "known presets: paper, quick, reduced, tiny"},
      {"config '" + (dir / "absent.toml").string() + "'", "absent.toml: file not found"},
      {"config '" + (dir / "slow.toml").string() + "'",
       "slow.toml:2: wire.speed_m_s = 0 is out of range; allowed: in [0.01, 100] m/s"},
  };
  for (const auto& c : cases) {
    const Result r = kerf(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << c.args << "\ngot: " << r.err;
    EXPECT_TRUE(r.out.empty()) << c.args;
  }
}

TEST(PresetsCommand, OneLineEach) {
  const Result r = kerf("presets");
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream lines(r.out);
  std::string line;
  std::size_t n = 0;
  for (const auto& p : presets()) {
    ASSERT_TRUE(std::getline(lines, line));
    EXPECT_EQ(line.rfind(p.name + " ", 0), 0u) << line;
    EXPECT_NE(line.find(p.description), std::string::npos) << line;
    ++n;
  }
  EXPECT_FALSE(std::getline(lines, line)) << "extra line: " << line;
  EXPECT_EQ(n, 4u);  // paper, quick, reduced, tiny
}

}  // namespace
}  // namespace kerf::config
