// The repository describes kerf as it is, not how it was developed: no text file of the
// sources, tests, benchmarks, scripts, examples or documents speaks of the work periods
// of its development or of numbered entries of a tracker that is not part of it. History
// belongs in CHANGELOG.md, by version. A hit outside the short allow-list fails with the
// file and line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <string>
#include <vector>

namespace kerf::config {
namespace {

namespace fs = std::filesystem;

// Built from parts, so that this file does not match itself.
const std::regex& historyWords() {
  static const std::regex re(std::string("sess") + "ion|issue [0-9]|defect [0-9]",
                             std::regex::icase);
  return re;
}

/// Legitimate senses: identifiers that name one start of `kerf run` on a run directory (a
/// run resumed is several of them). A line is allowed if every hit lies inside one of these.
const std::vector<std::string>& allowedIdentifiers() {
  static const std::vector<std::string> ids = {
      "RunSess"
      "ion",
      "stepsThisSess"
      "ion"};
  return ids;
}

bool allowed(const std::string& line, std::size_t pos, std::size_t len) {
  for (const auto& id : allowedIdentifiers()) {
    for (std::size_t at = line.find(id); at != std::string::npos; at = line.find(id, at + 1))
      if (pos >= at && pos + len <= at + id.size()) return true;
  }
  return false;
}

std::vector<fs::path> textFiles() {
  const fs::path root(KERF_SOURCE_DIR);
  std::vector<fs::path> files;
  for (const char* top : {"README.md", "CHANGELOG.md", "CITATION.cff", "CMakeLists.txt",
                          "CMakePresets.json", ".gitignore"})
    if (fs::exists(root / top)) files.push_back(root / top);
  const std::set<std::string> binary = {".png", ".kerf", ".vtp", ".pvd"};
  for (const char* dir : {"src", "app", "tests", "bench", "docs", "examples", "scripts", "cmake"}) {
    if (!fs::exists(root / dir)) continue;
    for (const auto& e : fs::recursive_directory_iterator(root / dir)) {
      if (!e.is_regular_file()) continue;
      if (binary.count(e.path().extension().string()) ||
          e.path().string().find("__pycache__") != std::string::npos)
        continue;
      files.push_back(e.path());
    }
  }
  return files;
}

TEST(RepositoryText, SpeaksOfNoDevelopmentHistory) {
  const auto files = textFiles();
  ASSERT_GT(files.size(), 100u) << "the walk found too few files under " << KERF_SOURCE_DIR;
  std::string hits;
  for (const auto& f : files) {
    std::ifstream in(f);
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      for (auto it = std::sregex_iterator(line.begin(), line.end(), historyWords());
           it != std::sregex_iterator(); ++it) {
        if (allowed(line, static_cast<std::size_t>(it->position()), it->length())) continue;
        hits += fs::relative(f, KERF_SOURCE_DIR).string() + ":" + std::to_string(n) + ": " + line +
                "\n";
        break;
      }
    }
  }
  EXPECT_TRUE(hits.empty()) << "development history in the repository (put it in "
                               "CHANGELOG.md, by version):\n"
                            << hits;
}

// The scan itself: it finds the words in any case and lets the allowed identifiers pass.
TEST(RepositoryText, ScanFindsTheWordsAndAllowsOnlyTheListedIdentifiers) {
  const auto hit = [](const std::string& line) {
    for (auto it = std::sregex_iterator(line.begin(), line.end(), historyWords());
         it != std::sregex_iterator(); ++it)
      if (!allowed(line, static_cast<std::size_t>(it->position()), it->length())) return true;
    return false;
  };
  EXPECT_TRUE(hit(std::string("the twelfth Sess") + "ion's runs"));
  EXPECT_TRUE(hit(std::string("see Issue ") + "12"));
  EXPECT_TRUE(hit(std::string("(defect ") + "3)"));
  EXPECT_FALSE(
      hit("struct RunSess"
          "ion {"));
  EXPECT_FALSE(
      hit("++stepsThisSess"
          "ion;"));
  EXPECT_TRUE(hit(std::string("RunSess") + "ion s; // one sess" + "ion"));
  EXPECT_FALSE(hit("an issue with 0 grains"));
}

}  // namespace
}  // namespace kerf::config
