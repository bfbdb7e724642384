// README's command table against the real command line: every subcommand that `kerf --help`
// lists has a row in README's "## Commands" table and every row a subcommand, and each row
// lists exactly the options that `kerf NAME --help` prints (-h/--help aside). The root's own
// options (--version) must appear in the same section. An option added to the code without
// its README entry, or documented but gone, fails here.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "common/kerf_cli.hpp"
#include "common/markdown.hpp"
#include "kerf/output/table.hpp"

namespace kerf::app {
namespace {

namespace fs = std::filesystem;
using Options = std::set<std::string>;

/// The entries of one block of a CLI11 help text ("Options:", "Subcommands:"): the first
/// word of each indented line up to the next blank line. For options the word is split at
/// commas ("-h,--help") and only the long names are kept.
std::vector<std::string> helpBlock(const std::string& help, const std::string& title) {
  std::istringstream in(help);
  std::string line;
  std::vector<std::string> out;
  bool inside = false;
  while (std::getline(in, line)) {
    if (!inside) {
      inside = line == title;
      continue;
    }
    if (line.find_first_not_of(' ') == std::string::npos) break;
    if (line.rfind("  ", 0) != 0) break;
    std::istringstream words(line);
    std::string first;
    words >> first;
    if (title != "Options:") {
      out.push_back(first);
      continue;
    }
    std::istringstream names(first);
    std::string name;
    while (std::getline(names, name, ','))
      if (name.rfind("--", 0) == 0) out.push_back(name);
  }
  return out;
}

Options longOptions(const std::string& help) {
  Options o;
  for (const auto& name : helpBlock(help, "Options:"))
    if (name != "--help") o.insert(name);
  return o;
}

Options optionsIn(const std::string& text) {
  static const std::regex option(R"(--[a-z][a-z0-9-]*)");
  Options o;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), option);
       it != std::sregex_iterator(); ++it)
    o.insert(it->str());
  return o;
}

/// README's command table: command name -> the options its first cell lists.
std::map<std::string, Options> readmeCommands(const std::string& commandsSection) {
  std::map<std::string, Options> rows;
  for (const auto& span : ::kerf::testing::codeSpans(commandsSection)) {
    if (span.text.rfind("kerf ", 0) != 0) continue;
    // Only the spans that open a table row: "| `kerf NAME ...` | what it does |".
    std::istringstream lines(commandsSection);
    std::string line;
    for (std::size_t n = 0; n < span.line && std::getline(lines, line);) ++n;
    if (line.rfind("| `kerf ", 0) != 0 || line.find(span.text) != 3) continue;
    std::istringstream words(span.text);
    std::string kerf, name;
    words >> kerf >> name;
    rows[name] = optionsIn(span.text);
  }
  return rows;
}

std::string readmeCommandsSection() {
  const std::string readme = platform::readFile(fs::path(KERF_SOURCE_DIR) / "README.md");
  return ::kerf::testing::sectionText(readme, "## Commands");
}

std::string listed(const Options& o) {
  std::string out;
  for (const auto& s : o) out += " " + s;
  return out.empty() ? " (none)" : out;
}

::kerf::testing::CliResult kerf(const std::string& args) {
  return ::kerf::testing::runKerfCli(args);
}

TEST(CliDocs, ParsersReadHelpTextsAndTableRows) {
  // The comparison below is only as good as these two readers: check them on known text.
  const std::string help =
      "Run it\nUsage: kerf run [OPTIONS] [config]\n\nPositionals:\n  config TEXT   a file\n\n"
      "Options:\n  -h,--help                   Print this help message and exit\n"
      "  --set TEXT ...              e.g. --set a.b=1, with --resume\n"
      "  --quiet                     no output\n\nSubcommands:\n  run    one run\n"
      "  sweep  many\n";
  EXPECT_EQ(longOptions(help), (Options{"--set", "--quiet"}));
  EXPECT_EQ(helpBlock(help, "Subcommands:"), (std::vector<std::string>{"run", "sweep"}));
  const std::string section =
      "| command | what it does |\n|---|---|\n"
      "| `kerf run [--out DIR] [--resume [--branch]]` | one run; see `--jobs` |\n"
      "| `kerf presets` | lists them |\n\n`kerf report DIR --flag` in a sentence is no row.\n";
  const auto rows = readmeCommands(section);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows.at("run"), (Options{"--out", "--resume", "--branch"}));
  EXPECT_TRUE(rows.at("presets").empty());
}

TEST(CliDocs, ReadmeCommandTableListsEverySubcommandAndItsOptions) {
  const auto root = kerf("--help");
  ASSERT_EQ(root.code, 0) << root.err;
  const std::vector<std::string> subcommands = helpBlock(root.out, "Subcommands:");
  // kerf has seven commands today; an empty list would mean the help format changed and
  // the comparison below checked nothing.
  ASSERT_GE(subcommands.size(), 7u) << root.out;

  const std::string section = readmeCommandsSection();
  ASSERT_FALSE(section.empty()) << "README.md has no \"## Commands\" section";
  const auto rows = readmeCommands(section);

  std::size_t optionsSeen = 0;
  for (const auto& name : subcommands) {
    SCOPED_TRACE("kerf " + name);
    const auto help = kerf(name + " --help");
    ASSERT_EQ(help.code, 0) << help.err;
    const Options cli = longOptions(help.out);
    optionsSeen += cli.size();
    const auto row = rows.find(name);
    if (row == rows.end()) {
      ADD_FAILURE() << "README's command table has no row for `kerf " << name
                    << "`; its options:" << listed(cli);
      continue;
    }
    Options undocumented, stale;
    for (const auto& o : cli)
      if (!row->second.count(o)) undocumented.insert(o);
    for (const auto& o : row->second)
      if (!cli.count(o)) stale.insert(o);
    EXPECT_TRUE(undocumented.empty())
        << "`kerf " << name
        << " --help` has options that README's row lacks:" << listed(undocumented);
    EXPECT_TRUE(stale.empty()) << "README's row for `kerf " << name
                               << "` lists options the command does not have:" << listed(stale);
  }
  EXPECT_GT(optionsSeen, 20u) << "the option lists came back nearly empty: help format changed?";
  for (const auto& [name, options] : rows)
    EXPECT_NE(std::find(subcommands.begin(), subcommands.end(), name), subcommands.end())
        << "README's command table has a row for `kerf " << name << "`, which is no command";

  // The root's options (--version) are documented in the same section.
  const Options inSection = optionsIn(section);
  for (const auto& o : longOptions(root.out))
    EXPECT_TRUE(inSection.count(o))
        << "README's \"## Commands\" does not mention `kerf " << o << "`";
}

// One version: `kerf --version` prints the CMake project's version, and README, the
// changelog's newest released entry (the first heading after "Unreleased") and
// CITATION.cff give the same.
TEST(CliDocs, ReadmeChangelogAndCitationGiveKerfsVersion) {
  const auto r = kerf("--version");
  ASSERT_EQ(r.code, 0) << r.output();
  std::smatch m;
  const std::string printed = r.out;
  ASSERT_TRUE(std::regex_search(printed, m, std::regex(R"(kerf (\d+\.\d+\.\d+))"))) << printed;
  const std::string version = m[1];
  const fs::path root(KERF_SOURCE_DIR);
  EXPECT_NE(platform::readFile(root / "README.md").find("kerf " + version), std::string::npos)
      << "README.md does not name kerf " << version;
  const std::string changelog = platform::readFile(root / "CHANGELOG.md");
  ASSERT_TRUE(std::regex_search(changelog, m, std::regex(R"(\n## (?!Unreleased\b)(\S+))")))
      << "no version heading";
  EXPECT_EQ(m[1], version) << "CHANGELOG.md's newest entry";
  const std::string citation = platform::readFile(root / "CITATION.cff");
  EXPECT_NE(citation.find("\nversion: " + version + "\n"), std::string::npos)
      << "CITATION.cff's version";
}

}  // namespace
}  // namespace kerf::app
