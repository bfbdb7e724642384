// The repository describes kerf as it is, not how it was developed: no text file of the
// sources, tests, benchmarks, scripts, examples or documents speaks of the work periods
// of its development or of numbered entries of a tracker that is not part of it. History
// belongs in CHANGELOG.md, by version. A hit outside the short allow-list fails with the
// file and line.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace kerf::config {
namespace {

namespace fs = std::filesystem;

// Built from parts, so that this file does not match itself.
const std::regex& historyWords() {
  static const std::regex re(std::string("sess") + "ion|issue\\s+[0-9]|defect\\s+[0-9]",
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

/// A file's lines joined by single spaces, each without its indentation and comment marker
/// (`///`, `//`, `#`, `*`, `>`), so that words a line break splits ("issue" at the end of
/// one comment line, its number at the start of the next) are found; `starts` holds where
/// each line begins in `text`.
struct JoinedLines {
  std::string text;
  std::vector<std::size_t> starts;
  int lineAt(std::size_t pos) const {
    return static_cast<int>(std::upper_bound(starts.begin(), starts.end(), pos) - starts.begin());
  }
};

JoinedLines joinLines(std::istream& in) {
  JoinedLines j;
  std::string line;
  while (std::getline(in, line)) {
    std::size_t b = line.find_first_not_of(" \t");
    if (b == std::string::npos) b = line.size();
    for (const char* marker : {"///", "//", "#", "*", ">"}) {
      if (line.compare(b, std::char_traits<char>::length(marker), marker) == 0) {
        b += std::char_traits<char>::length(marker);
        break;
      }
    }
    b = std::min(line.size(), line.find_first_not_of(" \t", b));
    if (!j.text.empty()) j.text += ' ';
    j.starts.push_back(j.text.size());
    j.text.append(line, b, std::string::npos);
  }
  return j;
}

/// The first hit of the history words outside the allowed identifiers, or npos.
std::size_t firstHit(const std::string& text, std::size_t from = 0) {
  for (auto it = std::sregex_iterator(text.begin() + static_cast<std::ptrdiff_t>(from), text.end(),
                                      historyWords());
       it != std::sregex_iterator(); ++it) {
    const std::size_t pos = from + static_cast<std::size_t>(it->position());
    if (!allowed(text, pos, static_cast<std::size_t>(it->length()))) return pos;
  }
  return std::string::npos;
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
    const JoinedLines j = joinLines(in);
    for (std::size_t pos = firstHit(j.text); pos != std::string::npos;) {
      const int n = j.lineAt(pos);
      const std::size_t end = n < static_cast<int>(j.starts.size()) ? j.starts[n] : j.text.size();
      hits += fs::relative(f, KERF_SOURCE_DIR).string() + ":" + std::to_string(n) + ": " +
              j.text.substr(j.starts[n - 1], end - j.starts[n - 1]) + "\n";
      pos = end < j.text.size() ? firstHit(j.text, end) : std::string::npos;
    }
  }
  EXPECT_TRUE(hits.empty()) << "development history in the repository (put it in "
                               "CHANGELOG.md, by version):\n"
                            << hits;
}

// The scan itself: it finds the words in any case and lets the allowed identifiers pass.
TEST(RepositoryText, ScanFindsTheWordsAndAllowsOnlyTheListedIdentifiers) {
  const auto hit = [](const std::string& text) {
    std::istringstream in(text);
    return firstHit(joinLines(in).text) != std::string::npos;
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
  // Split by a line break inside a comment, or in Markdown.
  EXPECT_TRUE(hit(std::string("/// left as they are (issue\n/// ") + "12's rule)"));
  EXPECT_TRUE(hit(std::string("the fix of defect\n") + "4"));
  EXPECT_FALSE(hit("an issue\n/// with 0 grains"));
}

}  // namespace
}  // namespace kerf::config
