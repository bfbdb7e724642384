// docs/MODEL.md against the config key registry (configKeys(), what `kerf config` prints):
// every key is documented there, and every key the documents name exists. The convention
// is the one docs/MODEL.md states under "How keys are written here": `section.key` in
// backticks anywhere, or the bare key under a "## " heading that names its table
// (`[removal]`); `name` and `deviations` are the top-level keys; a `section.xxx` whose
// xxx is a file extension (`grains.csv`, `wire.pvd`) is a file name, not a key; a span
// quoting kerf's "did you mean" message names a typo on purpose.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "common/markdown.hpp"
#include "kerf/config/config_toml.hpp"
#include "kerf/output/run_files.hpp"
#include "kerf/output/table.hpp"

namespace kerf::output {
namespace {

namespace fs = std::filesystem;

struct KeyScan {
  std::set<std::string> documented;  // registry keys the text documents
  std::vector<std::string> unknown;  // "line N: section.key" named but not in the registry
};

bool isFileExtension(const std::string& s) {
  static const std::set<std::string> ext = {"csv", "json", "vtp", "pvd", "png", "toml", "py",
                                            "cpp", "hpp",  "md",  "txt", "log", "kerf", "sh"};
  return ext.count(s) != 0;
}

/// Scans `markdown` for keys of `keys` (sections taken from the keys' prefixes).
/// `bareKeysUnderTables`: apply docs/MODEL.md's heading convention for bare keys.
KeyScan scanKeys(const std::string& markdown, const std::vector<std::string>& keys,
                 bool bareKeysUnderTables) {
  const std::set<std::string> known(keys.begin(), keys.end());
  std::set<std::string> sections, topLevel;
  for (const auto& k : keys) {
    const auto dot = k.find('.');
    (dot == std::string::npos ? topLevel : sections).insert(k.substr(0, dot));
  }
  // section.member, not part of a longer dotted or word token on the left.
  static const std::regex dotted(R"((^|[^A-Za-z0-9_.])([a-z_]+)\.([A-Za-z0-9_]+))");
  static const std::regex word(R"([A-Za-z_][A-Za-z0-9_]*)");
  static const std::regex table(R"(`\[([a-z_]+)\]`)");
  KeyScan scan;
  for (const auto& span : ::kerf::testing::codeSpans(markdown)) {
    const std::string& t = span.text;
    // kerf's own message about a misspelt key quotes the typo: not a key the text names.
    const bool quotesTypo = t.find("did you mean") != std::string::npos;
    for (auto it = std::sregex_iterator(t.begin(), t.end(), dotted); it != std::sregex_iterator();
         ++it) {
      const std::string section = (*it)[2], member = (*it)[3];
      if (!sections.count(section) || isFileExtension(member)) continue;
      const std::string key = section + "." + member;
      if (known.count(key))
        scan.documented.insert(key);
      else if (!quotesTypo)
        scan.unknown.push_back("line " + std::to_string(span.line) + ": " + key);
    }
    std::string headingTable;
    std::smatch m;
    if (bareKeysUnderTables && std::regex_search(span.heading, m, table)) headingTable = m[1];
    for (auto it = std::sregex_iterator(t.begin(), t.end(), word); it != std::sregex_iterator();
         ++it) {
      const auto pos = static_cast<std::size_t>(it->position());
      const auto end = pos + static_cast<std::size_t>(it->length());
      if ((pos > 0 && t[pos - 1] == '.') || (end < t.size() && t[end] == '.')) continue;
      const std::string w = it->str();
      if (topLevel.count(w)) scan.documented.insert(w);
      if (!headingTable.empty() && known.count(headingTable + "." + w))
        scan.documented.insert(headingTable + "." + w);
    }
  }
  return scan;
}

std::vector<std::string> registryKeys() {
  std::vector<std::string> out;
  for (const auto& k : config::configKeys()) out.push_back(k.key);
  return out;
}

std::string repoFile(const std::string& relative) {
  const fs::path p = fs::path(KERF_SOURCE_DIR) / relative;
  EXPECT_TRUE(fs::exists(p)) << p;
  return fs::exists(p) ? platform::readFile(p) : std::string{};
}

std::string joined(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += "\n  " + s;
  return out;
}

TEST(DocsCoverage, ScannerFollowsTheConventionOfModelMd) {
  // A key missing from a text, a key named that does not exist, the bare-key convention,
  // a span wrapped over two lines, file names, fenced code: the scanner must tell them
  // apart, or the two tests below could pass on a document that does not document.
  const std::vector<std::string> keys = {"name",          "wire.speed_m_s",  "wire.sides",
                                         "removal.alpha", "removal.n",       "grains.count",
                                         "grains.seed",   "output.vtk_every"};
  const std::string doc =
      "# Title\n"
      "The wire runs at `wire.speed_m_s`; its files are `wire.pvd` and `grains.csv`.\n"
      "`name` names the run; `wire.bogus_um` is a typo, and `--set\n"
      "grains.count=10` wraps a line. A plain wire.sides is not code.\n"
      "`unknown key 'wire.sped' (did you mean 'wire.speed_m_s'?)` quotes a typo.\n"
      "\n"
      "## 2. Removal (`[removal]`)\n"
      "Exponent `n`, and `alpha = 2` here; `sides` is not a removal key.\n"
      "```toml\n"
      "\"output.vtk_every\" = 5\n"
      "\"process.period_us\" = 5\n"
      "```\n"
      "## 3. Next\n"
      "`alpha` out of its section documents nothing.\n";
  const KeyScan s = scanKeys(doc, keys, true);
  const std::set<std::string> expected = {"wire.speed_m_s", "name",          "grains.count",
                                          "removal.n",      "removal.alpha", "output.vtk_every"};
  EXPECT_EQ(s.documented, expected);
  // "process" is no section of these keys, so its key is not flagged.
  EXPECT_EQ(s.unknown, std::vector<std::string>{"line 3: wire.bogus_um"});
  // Without the heading convention the bare keys document nothing.
  const KeyScan plain = scanKeys(doc, keys, false);
  EXPECT_EQ(plain.documented.count("removal.n"), 0u);
  EXPECT_EQ(plain.documented.count("removal.alpha"), 0u);
}

TEST(DocsCoverage, ModelMdDocumentsEveryKeyOfTheRegistry) {
  const KeyScan s = scanKeys(repoFile("docs/MODEL.md"), registryKeys(), true);
  std::vector<std::string> missing;
  for (const auto& k : config::configKeys())
    if (!s.documented.count(k.key)) missing.push_back(k.key + " (" + k.meaning + ")");
  EXPECT_TRUE(missing.empty()) << "keys of `kerf config` that docs/MODEL.md does not document "
                                  "(write them as `section.key`, see its \"How keys are "
                                  "written here\"):"
                               << joined(missing);
}

TEST(DocsCoverage, ModelMdNamesOnlyKeysOfTheRegistry) {
  const KeyScan s = scanKeys(repoFile("docs/MODEL.md"), registryKeys(), true);
  EXPECT_TRUE(s.unknown.empty()) << "docs/MODEL.md names keys that `kerf config` does not know:"
                                 << joined(s.unknown);
}

TEST(DocsCoverage, UserDocumentsNameOnlyKeysOfTheRegistry) {
  for (const char* doc :
       {"README.md", "docs/USER-GUIDE.md", "docs/ARCHITECTURE.md", "docs/GLOSSARY.md"}) {
    const KeyScan s = scanKeys(repoFile(doc), registryKeys(), false);
    EXPECT_TRUE(s.unknown.empty())
        << doc << " names keys that `kerf config` does not know:" << joined(s.unknown);
  }
}

/// Every identifier written inside a code span of `markdown`.
std::set<std::string> spanWords(const std::string& markdown) {
  static const std::regex word(R"([A-Za-z_][A-Za-z0-9_]*)");
  std::set<std::string> out;
  for (const auto& span : ::kerf::testing::codeSpans(markdown))
    for (auto it = std::sregex_iterator(span.text.begin(), span.text.end(), word);
         it != std::sregex_iterator(); ++it)
      out.insert(it->str());
  return out;
}

TEST(DocsCoverage, UserGuideDocumentsEveryColumnAndSummaryField) {
  // The run's files are a contract ("each column of each CSV, each summary.json
  // field"): a column or field added to the code without its entry in docs/USER-GUIDE.md
  // fails here.
  const std::set<std::string> words = spanWords(repoFile("docs/USER-GUIDE.md"));
  std::vector<std::string> missing;
  const std::pair<const char*, const std::vector<std::string>*> tables[] = {
      {"steps.csv", &stepsColumns()},         {"partitions.csv", &partitionsColumns()},
      {"events.csv", &eventsColumns()},       {"profile.csv", &profileColumns()},
      {"grains_start.csv", &grainsColumns()}, {"forces.csv", &forcesColumns()}};
  for (const auto& [file, columns] : tables)
    for (const auto& c : *columns)
      if (!words.count(c)) missing.push_back(std::string(file) + " column " + c);
  // Every field summary.json can hold: a summary of an empty run with its set-up.
  const saw::SetupInfo setup;
  const nlohmann::json summary =
      summaryJson(Config{}, saw::Results{}, {}, 0.0, &setup, Vec3::Zero());
  ASSERT_GT(summary.size(), 40u);
  for (const auto& [field, value] : summary.items()) {
    if (!words.count(field)) missing.push_back("summary.json field " + field);
    if (value.is_object())
      for (const auto& [sub, subValue] : value.items())
        if (!words.count(sub)) missing.push_back("summary.json field " + field + "." + sub);
  }
  EXPECT_TRUE(missing.empty()) << "docs/USER-GUIDE.md does not document (in backticks):"
                               << joined(missing);
}

}  // namespace
}  // namespace kerf::output
