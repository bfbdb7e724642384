// Numbers the documents quote from the code, held to it: the preset table of
// docs/USER-GUIDE.md against the presets themselves, and the default run's step count and
// widths in README.md and docs/USER-GUIDE.md against the stored summary of that run
// (docs/data/default_run_summary.json, written by scripts/user_guide_figures.sh), which in
// turn must be a run of the current default (its deviations are the default preset's).
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "kerf/config/config_toml.hpp"
#include "kerf/config/presets.hpp"
#include "kerf/platform/files.hpp"

namespace kerf::config {
namespace {

namespace fs = std::filesystem;

std::string doc(const char* path) {
  return platform::readFile(fs::path(KERF_SOURCE_DIR) / path);
}

std::vector<std::string> cells(const std::string& row) {
  std::vector<std::string> out;
  std::string cell;
  for (std::size_t i = 1; i < row.size(); ++i) {
    if (row[i] == '|') {
      out.push_back(cell);
      cell.clear();
    } else {
      cell += row[i];
    }
  }
  for (auto& c : out) {
    c.erase(0, c.find_first_not_of(' '));
    c.erase(c.find_last_not_of(' ') + 1);
  }
  return out;
}

/// The first word of a cell ("4800 (480 at this L)" -> "4800").
std::string firstWord(const std::string& cell) {
  return cell.substr(0, cell.find(' '));
}

/// Two values as the docs and `kerf config` write them: equal as numbers, or as words.
bool sameValue(const std::string& doc, const std::string& code) {
  try {
    std::size_t a = 0, b = 0;
    const double x = std::stod(doc, &a), y = std::stod(code, &b);
    if (a == doc.size() && b == code.size()) return x == y;
  } catch (const std::exception&) {
  }
  return doc == code;
}

TEST(DocsFacts, UserGuidePresetTableQuotesThePresets) {
  const std::string text = doc("docs/USER-GUIDE.md");
  const Config quick = presetConfig("quick"), paper = presetConfig("paper");
  std::istringstream in(text);
  std::string line;
  bool inTable = false;
  int rows = 0;
  while (std::getline(in, line)) {
    if (line.rfind("| key | quick | paper |", 0) == 0) {
      inTable = true;
      continue;
    }
    if (!inTable) continue;
    if (line.empty() || line[0] != '|') break;
    const auto c = cells(line);
    if (c.size() < 3 || c[0].size() < 3 || c[0].front() != '`') continue;  // the rule line
    const std::string key = c[0].substr(1, c[0].size() - 2);
    ++rows;
    EXPECT_TRUE(sameValue(firstWord(c[1]), valueText(quick, key)))
        << key << ": the guide says quick = " << c[1] << ", the preset " << valueText(quick, key);
    // "–" marks a key the paper does not state; its default is kerf's own.
    if (c[2].rfind("–", 0) != 0) {
      EXPECT_TRUE(sameValue(firstWord(c[2]), valueText(paper, key)))
          << key << ": the guide says paper = " << c[2] << ", the preset " << valueText(paper, key);
    }
  }
  EXPECT_GE(rows, 10) << "docs/USER-GUIDE.md has no `| key | quick | paper |` table";
  // Every model key in which quick differs from the paper is a row of it.
  for (const std::string& d : differencesFromPaper(quick)) {
    const std::string key = d.substr(0, d.find(' '));
    if (key.rfind("output.", 0) == 0) continue;  // output only, not a model deviation
    EXPECT_NE(text.find("| `" + key + "` |"), std::string::npos)
        << "the guide's preset table lacks " << key;
  }
}

TEST(DocsFacts, DefaultRunQuotedFromItsSummary) {
  const auto summary = nlohmann::json::parse(doc("docs/data/default_run_summary.json"));
  // A run of the current default: the preset's deviations, word for word.
  const Config def = presetConfig(kDefaultPreset);
  EXPECT_EQ(summary.at("deviations").get<std::vector<std::string>>(), def.deviations)
      << "docs/data/default_run_summary.json is not a run of the current default: run "
         "scripts/user_guide_figures.sh again";
  const int steps = summary.at("steps").get<int>();
  char widths[128];
  std::snprintf(widths, sizeof widths, "kerf width %.2f um",
                summary.at("kerf_width_um").get<double>());
  for (const char* path : {"README.md", "docs/USER-GUIDE.md"}) {
    const std::string text = doc(path);
    // kerf run's last line: "stationary sawing after N steps" or "not stationary after N".
    const std::regex after(R"((?:stationary sawing|not stationary) after (\d+) steps)");
    int quoted = 0;
    for (auto it = std::sregex_iterator(text.begin(), text.end(), after);
         it != std::sregex_iterator(); ++it, ++quoted)
      EXPECT_EQ(std::stoi((*it)[1]), steps) << path << " quotes " << it->str();
    EXPECT_GT(quoted, 0) << path << " does not quote the default run's steps";
    EXPECT_NE(text.find(widths), std::string::npos)
        << path << " does not quote \"" << widths << '"';
  }
}

}  // namespace
}  // namespace kerf::config
