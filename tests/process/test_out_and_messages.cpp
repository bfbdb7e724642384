// Regression: a bad --out is refused up front (exit 2, naming --out, with
// nothing created), and each listed message names what is wrong.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <vector>

#include "run_helpers.hpp"

namespace fs = std::filesystem;
using namespace kerf::testing;

namespace {

// The shortest run of the tiny preset the config allows: 2 process steps of 0.5 us.
const std::string kRun =
    "--preset tiny --set process.max_steps=2 --set process.window_steps=2 "
    "--set process.period_us=0.5 --set output.vtk_every=0 --threads 1 --quiet";

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> v;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) v.push_back(e.path().filename().string());
  return v;
}

void expectRefusedOut(const CommandResult& r, const std::string& what, const std::string& why) {
  EXPECT_EQ(r.exitCode, 2) << what << "\n" << r.output;
  EXPECT_NE(r.output.find("--out '"), std::string::npos) << what << ": " << r.output;
  EXPECT_NE(r.output.find(why), std::string::npos) << what << ": " << r.output;
  EXPECT_EQ(r.output.find("filesystem error"), std::string::npos) << what << ": " << r.output;
}

std::string sh(const std::string& s) {
  return "'" + s + "'";
}

/// Runs a shell command line; stdout and stderr together.
CommandResult shell(const std::string& cmd) {
  return runShell(cmd);
}

/// `kerf ARGS` with the stand-in Python.
CommandResult kerfRun(const std::string& args) {
  return shell(noFigures() + KERF_EXE + " " + args);
}
}  // namespace

TEST(OutDirectory, AFileProcAndTooLongNamesAreRefusedUpFront) {
  const fs::path base = freshDir("cli-out");
  fs::create_directories(base);
  // An empty file where the directory should be: left as it was.
  const fs::path file = base / "empty-file";
  std::ofstream(file).close();
  expectRefusedOut(kerfRun("run " + kRun + " --out " + sh(file.string())), "file",
                   "not a directory");
  expectRefusedOut(kerfRun("run " + kRun + " --out " + sh((file / "sub").string())), "file/sub",
                   "not a directory");
  expectRefusedOut(kerfRun("grains --count 3 --out " + sh(file.string())), "grains file",
                   "not a directory");
  EXPECT_TRUE(fs::is_regular_file(file));
  EXPECT_EQ(fs::file_size(file), 0u);
  // A kernel file system.
  expectRefusedOut(kerfRun("run " + kRun + " --out /proc/kerf-test-run"), "/proc",
                   "kernel file system");
  // A name longer than the file system allows (255 bytes).
  const fs::path longName = base / std::string(300, 'a');
  expectRefusedOut(kerfRun("run " + kRun + " --out " + sh(longName.string())), "long name",
                   "300 characters");
  // A 4085-character path: it fits the system's limit, the run's files do not. It used to
  // leave partial directories that then blocked a retry; now nothing is created.
  fs::path deep = base / "deep";
  while (deep.string().size() < 4085 - 201) deep /= std::string(200, 'd');
  deep /= std::string(4085 - deep.string().size() - 1, 'e');
  ASSERT_EQ(deep.string().size(), 4085u);
  expectRefusedOut(kerfRun("run " + kRun + " --out " + sh(deep.string())), "4085 chars",
                   "characters long");
  EXPECT_EQ(entries(base), std::vector<std::string>{"empty-file"}) << "nothing may be created";
}

TEST(OutDirectory, NoPermissionIsRefusedUpFront) {
  const fs::path base = freshDir("cli-out-perm");
  fs::create_directories(base);
  ::chmod(base.c_str(), 0555);
  // root may write anywhere: then the run is made by the unprivileged user nobody.
  std::string prefix;
  if (::geteuid() == 0) {
    if (std::system("setpriv --reuid=65534 --regid=65534 --clear-groups true 2>/dev/null") != 0)
      GTEST_SKIP() << "running as root and setpriv cannot drop to nobody";
    prefix = "setpriv --reuid=65534 --regid=65534 --clear-groups ";
  }
  const CommandResult r = shell(noFigures() + prefix + KERF_EXE + " run " + kRun + " --out " +
                                sh((base / "run").string()));
  ::chmod(base.c_str(), 0755);
  expectRefusedOut(r, "read-only directory", "no permission");
  EXPECT_TRUE(entries(base).empty());
}

TEST(OutDirectory, AReadOnlyFileSystemIsRefusedUpFront) {
  // A read-only tmpfs in a private mount namespace (needs root; it vanishes with the shell).
  const fs::path base = freshDir("cli-out-ro");
  fs::create_directories(base);
  if (::geteuid() != 0 || std::system("unshare -m true 2>/dev/null") != 0)
    GTEST_SKIP() << "no private mount namespace (needs root): read-only case not run";
  const CommandResult r = shell(
      "unshare -m sh -c " + sh("mount -t tmpfs -o ro tmpfs " + base.string() + " && " + KERF_EXE +
                               " run " + kRun + " --out " + (base / "run").string()));
  if (r.output.find("mount:") != std::string::npos) GTEST_SKIP() << "cannot mount: " << r.output;
  expectRefusedOut(r, "ro fs", "read-only");
}

TEST(Messages, AnUnknownCommandNamesTheCandidates) {
  const CommandResult r = kerfRun("runn --preset tiny");
  EXPECT_EQ(r.exitCode, 2);
  for (const char* word : {"unknown command 'runn'", "did you mean 'run'?", "sweep", "grains"})
    EXPECT_NE(r.output.find(word), std::string::npos) << word << ": " << r.output;
}

TEST(Messages, CommandLineRangesAreReadable) {
  // CLI11's NonNegativeNumber printed DBL_MAX with its 309 digits; --jobs 0 said "not in
  // range 0 to ...", i.e. that 0 was not >= 0.
  const std::string study =
      (fs::path(KERF_SOURCE_DIR) / "examples" / "debris_reduced.toml").string();
  const std::vector<std::pair<std::string, std::string>> cases{
      {"run --threads -1", "--threads: -1 is out of range; allowed: an integer from 0 to 4096"},
      {"run --threads 1.5",
       "--threads: '1.5' is not an integer (decimal digits, an optional "
       "'-'); allowed: an integer from 0"},
      {"sweep " + sh(study) + " --jobs 0", "--jobs: 0 is out of range; allowed: an integer from 1"},
      {"sweep " + sh(study) + " --case -2", "--case: -2 is out of range"},
      {"bench --pressure 0", "--pressure: 0 is out of range; allowed: a number > 0"},
  };
  for (const auto& [args, expected] : cases) {
    const CommandResult r = kerfRun(args);
    EXPECT_EQ(r.exitCode, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << args << ": " << r.output;
    EXPECT_FALSE(std::regex_search(r.output, std::regex("[0-9]{20}"))) << args << ": " << r.output;
  }
}

TEST(Messages, AHugeWireDiameterIsBadInput) {
  // It was simulated and reported as a blow-up (exit 1).
  const fs::path out = freshDir("cli-wire");
  const CommandResult r =
      kerfRun("run " + kRun + " --set wire.diameter_um=1e300 --out " + sh(out.string()));
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("wire.diameter_um = 1e+300 is out of range; allowed: in [10, 1000] um"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Messages, ADirectoryNamedCheckpointIsNotACheckpoint) {
  // It said "... starts with ''" (exit 1).
  const fs::path out = freshDir("cli-ckdir");
  fs::create_directories(out / "checkpoint.kerf");
  const CommandResult r = kerfRun("run --resume --quiet --out " + sh(out.string()));
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("is not a checkpoint file (a directory?)"), std::string::npos)
      << r.output;
}

TEST(Messages, GrainsTakesTheGritsTheConfigTakes) {
  // `kerf grains --grit f800` was accepted while grains.grit = "f800" is refused.
  const fs::path out = freshDir("cli-grit");
  const CommandResult r = kerfRun("grains --grit f800 --count 3 --out " + sh(out.string()));
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("--grit 'f800': unknown grit (did you mean 'F800'?)"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(kerfRun("grains --grit F800 --count 3 --out " + sh(out.string())).exitCode, 0);
}

TEST(Messages, TheNameKeyStaysInsideOut) {
  // name = "../../x" wrote the default output directory out/../../x-<time>.
  const fs::path cwd = freshDir("cli-name") / "a" / "b";
  fs::create_directories(cwd);
  const CommandResult r = shell("cd " + sh(cwd.string()) + " && " + noFigures() + KERF_EXE +
                                " run " + kRun + " --set name=../../x");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const std::vector<std::string> made = entries(cwd / "out");
  ASSERT_EQ(made.size(), 1u);
  EXPECT_EQ(made[0].find('/'), std::string::npos);
  EXPECT_EQ(made[0].rfind("_._.._x-", 0), 0u) << made[0];
  EXPECT_TRUE(fs::exists(cwd / "out" / made[0] / "summary.json"));
  EXPECT_EQ(entries(cwd.parent_path()), std::vector<std::string>{"b"}) << "nothing outside out/";
  EXPECT_EQ(entries(cwd.parent_path().parent_path()), std::vector<std::string>{"a"});
}

TEST(Messages, AKillWhileTheFiguresAreDrawnLeavesNothingInTmp) {
  // The figure script was written to $TMPDIR/kerf-figures-*.py and the child's output to
  // kerf-proc-*; a kill while the figures were drawn left them there. A stand-in Python
  // (KERF_PYTHON) passes the import check, then kills kerf while it "draws".
  const fs::path dir = freshDir("cli-figtmp");
  const fs::path run = dir / "run", tmp = dir / "tmp", python = dir / "python";
  fs::create_directories(tmp);
  ASSERT_EQ(kerfRun("run " + kRun + " --out " + sh(run.string())).exitCode, 0);
  std::ofstream(python) << "#!/bin/sh\ncase \"$2\" in \"import sys\"*) exit 0;; esac\n"
                           "kill -KILL $PPID\nexit 0\n";
  fs::permissions(python, fs::perms::owner_all);
  const CommandResult r =
      shell("cd / && TMPDIR=" + sh(tmp.string()) + " KERF_PYTHON=" + sh(python.string()) + " " +
            KERF_EXE + " report " + sh(run.string()));
  EXPECT_EQ(r.exitCode, 128 + 9) << "the stand-in killed kerf while drawing: " << r.output;
  for (const std::string& name : entries(tmp))
    EXPECT_NE(name.rfind("kerf-", 0), 0u) << "left in TMPDIR: " << name;
}

TEST(Messages, AResumeWithAnotherConfigNamesTheKeys) {
  const fs::path out = freshDir("cli-mismatch");
  ASSERT_EQ(kerfRun("run " + kRun + " --out " + sh(out.string())).exitCode, 0);
  const std::string steps = slurp(out / "steps.csv");
  const CommandResult r = kerfRun("run --resume --quiet --out " + sh(out.string()) +
                                  " --set process.max_steps=3 --set removal.alpha=3");
  EXPECT_EQ(r.exitCode, 2) << r.output;
  for (const char* word : {"another configuration", "process.max_steps = 3 (checkpoint: 2)",
                           "removal.alpha = 3 (checkpoint: 2)", "--branch"})
    EXPECT_NE(r.output.find(word), std::string::npos) << word << ": " << r.output;
  EXPECT_EQ(slurp(out / "steps.csv"), steps);
}

TEST(Messages, AResumeNeedsNoConfigTomlTheCheckpointHoldsIt) {
  // A deleted DIR/config.toml made resume impossible. Here the run is cut as if killed in
  // its end phase: the resume redoes it from the checkpoint's config, to the same summary,
  // and writes config.toml again.
  const fs::path out = freshDir("cli-noconfig");
  ASSERT_EQ(kerfRun("run " + kRun + " --out " + sh(out.string())).exitCode, 0);
  const std::string config = slurp(out / "config.toml");
  auto before = nlohmann::json::parse(slurp(out / "summary.json"));
  fs::remove(out / "config.toml");
  fs::remove(out / "summary.json");
  const CommandResult r = kerfRun("run --resume --out " + sh(out.string()));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("from its checkpoint (config.toml is missing)"), std::string::npos)
      << r.output;
  EXPECT_EQ(slurp(out / "config.toml"), config);
  auto after = nlohmann::json::parse(slurp(out / "summary.json"));
  before.erase("wall_time_s");
  after.erase("wall_time_s");
  EXPECT_EQ(after.dump(), before.dump());
}

TEST(Messages, ACorruptCheckpointIsBadInput) {
  // The exit-code rule: a checkpoint that does not load is bad input (exit 2, was 1),
  // named, with the run's files left as they are.
  const fs::path out = freshDir("cli-corrupt");
  ASSERT_EQ(kerfRun("run " + kRun + " --out " + sh(out.string())).exitCode, 0);
  fs::remove(out / "summary.json");  // as if killed in the end phase: a resume has work to do
  std::string bytes = slurp(out / "checkpoint.kerf");
  bytes[bytes.size() / 2] ^= 0x5a;  // one byte of the payload: the checksum no longer fits
  std::ofstream(out / "checkpoint.kerf", std::ios::binary) << bytes;
  const std::string steps = slurp(out / "steps.csv");
  const CommandResult r = kerfRun("run --resume --quiet --out " + sh(out.string()));
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("checkpoint.kerf"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("left as they are"), std::string::npos) << r.output;
  EXPECT_EQ(slurp(out / "steps.csv"), steps);
  EXPECT_FALSE(fs::exists(out / "summary.json"));
}
