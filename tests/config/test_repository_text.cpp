// The repository describes kerf as it is, not how it was developed: no text file of the
// sources, tests, benchmarks, scripts, examples or documents speaks of the work periods
// of its development or of numbered entries of a tracker that is not part of it. History
// belongs in CHANGELOG.md, by version. A hit outside the short allow-list fails with the
// file and line. And every citation of docs/MODEL.md by section number names a section
// that docs/MODEL.md has.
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
  for (const char* dir :
       {"src", "app", "python", "tests", "bench", "docs", "examples", "scripts", "cmake"}) {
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

/// The section numbers of docs/MODEL.md, read from its headings ("## 3. The stepwise ...").
std::set<int> modelSections() {
  std::ifstream in(fs::path(KERF_SOURCE_DIR) / "docs" / "MODEL.md");
  std::set<int> numbers;
  static const std::regex heading("^## ([0-9]+)\\. ");
  std::smatch m;
  for (std::string line; std::getline(in, line);)
    if (std::regex_search(line, m, heading)) numbers.insert(std::stoi(m[1].str()));
  return numbers;
}

/// Citations of docs/MODEL.md by section: "MODEL.md 3", "docs/MODEL.md §5", "MODEL.md 3's",
/// also split by a line break; group 1 is the number, group 2 a subsection (".1") if any,
/// group 3 the end of a range ("5-7").
const std::regex& modelCitation() {
  static const std::regex re(
      "\\bMODEL(?:\\.md)?(?:'s)? ?(?:\xC2\xA7 ?)?([0-9]+)(\\.[0-9]+)?(?:-([0-9]+))?");
  return re;
}

/// Whether a citation (a match of modelCitation()) names sections of `sections` only: its
/// number, and the end of its range if it has one; a subsection never, docs/MODEL.md has none.
bool namesSections(const std::smatch& m, const std::set<int>& sections) {
  return sections.count(std::stoi(m[1].str())) && !m[2].matched &&
         (!m[3].matched || sections.count(std::stoi(m[3].str())));
}

/// The citations in `text` that name a section `sections` lacks, and how many there are in all.
std::vector<std::string> badCitations(const std::string& text, const std::set<int>& sections,
                                      std::size_t* count = nullptr) {
  std::vector<std::string> bad;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), modelCitation());
       it != std::sregex_iterator(); ++it) {
    if (count) ++*count;
    if (!namesSections(*it, sections))
      bad.push_back(std::to_string(it->position()) + "\t" + it->str());
  }
  return bad;
}

// Every citation of docs/MODEL.md by number in the repository's text files names a section
// that exists (a number of one of its "## N." headings). Only the range can be checked:
// whether the cited section is the one that describes the code or text beside it, no test
// can tell; the second and later numbers of a list ("MODEL.md 5, 1") are not checked either.
TEST(RepositoryText, ModelCitationsNameSectionsThatExist) {
  const std::set<int> sections = modelSections();
  ASSERT_GE(sections.size(), 10u) << "too few numbered headings in docs/MODEL.md";
  std::string hits;
  std::size_t citations = 0;
  for (const auto& f : textFiles()) {
    std::ifstream in(f);
    const JoinedLines j = joinLines(in);
    for (const std::string& b : badCitations(j.text, sections, &citations)) {
      const std::size_t tab = b.find('\t');
      hits += fs::relative(f, KERF_SOURCE_DIR).string() + ":" +
              std::to_string(j.lineAt(std::stoul(b.substr(0, tab)))) + ": " + b.substr(tab + 1) +
              "\n";
    }
  }
  EXPECT_GT(citations, 100u) << "the scan found too few citations of docs/MODEL.md";
  EXPECT_TRUE(hits.empty()) << "citations of sections docs/MODEL.md does not have (its "
                               "headings number "
                            << *sections.begin() << " to " << *sections.rbegin() << "):\n"
                            << hits;
}

// The citation scan itself: what it accepts and what it rejects. The examples are built from
// parts, so that this file does not cite sections that do not exist.
TEST(RepositoryText, ModelCitationScanRejectsMissingSectionsAndSubsections) {
  const std::set<int> s = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};
  const auto bad = [&](const std::string& text) {
    std::istringstream in(text);
    return badCitations(joinLines(in).text, s).size();
  };
  const std::string model = "MODEL", sec = "\xC2\xA7";  // the section sign in UTF-8
  EXPECT_EQ(bad("(" + model + ".md 3), docs/" + model + ".md " + sec + "11, " + model +
                ".md 3's, " + model + ".md 5-7"),
            0u);
  EXPECT_EQ(bad("(" + model + ".md 12)"), 1u);
  EXPECT_EQ(bad("docs/" + model + ".md " + sec + "0"), 1u);
  EXPECT_EQ(bad("(" + model + ".md 2.1, paper section 6)"), 1u);
  EXPECT_EQ(bad(model + " 2.3"), 1u);
  EXPECT_EQ(bad(model + ".md 5-12"), 1u);
  // Split by a line break inside a comment; a sentence's full stop is not a subsection.
  EXPECT_EQ(bad("// the range of " + model + ".md\n// 14"), 1u);
  EXPECT_EQ(bad("the end of " + model + ".md. 14 grains"), 0u);
  EXPECT_EQ(bad("(" + model + ".md 9)."), 0u);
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
