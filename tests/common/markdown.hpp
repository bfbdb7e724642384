#pragma once
// Reading the repository's Markdown documents from a test: the code spans (inline and
// fenced), each with its line and the level-2 heading it stands under. Used by the tests
// that hold the documents to the code (docs/MODEL.md against the key registry, README's
// command table against the `--help` texts).
#include <cstddef>
#include <sstream>
#include <string>
#include <vector>

namespace kerf::testing {

struct CodeSpan {
  std::string text;     // the span's content; a line break inside it reads as a space
  std::size_t line;     // 1-based line where it starts
  std::string heading;  // the last "## " heading line before it ("" before the first)
};

/// Every code span of `markdown`: inline spans (a run of n backticks up to the next run of
/// exactly n, possibly across lines of one paragraph; an unclosed one ends at a blank line
/// and is not a span) and every line of a fenced block (``` lines) as a span of its own.
inline std::vector<CodeSpan> codeSpans(const std::string& markdown) {
  std::vector<CodeSpan> out;
  std::istringstream in(markdown);
  std::string line, heading, current, currentHeading;
  std::size_t number = 0, currentLine = 0, open = 0;  // open: backticks of the open span
  bool fence = false;
  while (std::getline(in, line)) {
    ++number;
    if (open == 0) {
      if (line.rfind("```", 0) == 0) {
        fence = !fence;
        continue;
      }
      if (fence) {
        out.push_back({line, number, heading});
        continue;
      }
      if (line.rfind("## ", 0) == 0) heading = line;
    }
    if (line.find_first_not_of(" \t") == std::string::npos) {
      open = 0;  // a paragraph ends: an unclosed backtick was a literal one
      continue;
    }
    for (std::size_t i = 0; i < line.size();) {
      if (line[i] != '`') {
        if (open != 0) current += line[i];
        ++i;
        continue;
      }
      std::size_t j = i;
      while (j < line.size() && line[j] == '`') ++j;
      const std::size_t run = j - i;
      if (open == 0) {
        open = run;
        current.clear();
        currentLine = number;
        currentHeading = heading;
      } else if (run == open) {
        out.push_back({current, currentLine, currentHeading});
        open = 0;
      } else {
        current.append(line, i, run);
      }
      i = j;
    }
    if (open != 0) current += ' ';
  }
  return out;
}

/// The lines of `markdown` from the heading line `heading` (exact) to the next heading of
/// the same or a higher level (outside fenced blocks), without the heading itself; "" when
/// it has no such heading.
inline std::string sectionText(const std::string& markdown, const std::string& heading) {
  const std::size_t level = heading.find_first_not_of('#');
  std::istringstream in(markdown);
  std::string line, out;
  bool inside = false, fence = false;
  while (std::getline(in, line)) {
    if (!inside) {
      inside = line == heading;
      continue;
    }
    if (line.rfind("```", 0) == 0) fence = !fence;
    const std::size_t hashes = line.find_first_not_of('#');
    if (!fence && hashes != std::string::npos && hashes > 0 && hashes <= level &&
        line[hashes] == ' ')
      break;
    out += line + '\n';
  }
  return out;
}

}  // namespace kerf::testing
