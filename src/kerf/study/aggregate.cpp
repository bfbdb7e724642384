#include "kerf/study/aggregate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "kerf/analysis/stationarity.hpp"
#include "kerf/output/run_files.hpp"
#include "kerf/output/table.hpp"
#include "kerf/platform/python_interpreter.hpp"
#include "kerf/study/python_scripts.hpp"  // generated from src/kerf/study/python/*.py

namespace kerf::study {
namespace fs = std::filesystem;

std::vector<SweepCase> expandTolerant(const config::Study& study) {
  std::vector<SweepCase> out;
  for (auto& c : config::expandAll(study)) {
    std::string error = c.error;
    out.push_back({std::move(c), std::move(error)});
  }
  return out;
}

fs::path caseDir(const fs::path& dir, const config::StudyCase& c) {
  return dir / "cases" / c.id;
}

std::vector<std::string> resultFields() {
  std::vector<std::string> f = config::summaryFields();
  auto at = std::find(f.begin(), f.end(), "steps");
  f.insert(at, "converged");
  return f;
}

Summary readSummary(const fs::path& runDir) {
  Summary s;
  const fs::path file = runDir / "summary.json";
  if (!fs::exists(file)) return s;
  try {
    const auto j = nlohmann::json::parse(platform::readFile(file));
    for (const auto& f : resultFields()) {
      double v = std::nan("");
      if (j.contains(f)) {
        const auto& x = j.at(f);
        if (x.is_boolean()) v = x.get<bool>() ? 1.0 : 0.0;
        if (x.is_number()) v = x.get<double>();
      }
      s.values[f] = v;
    }
    // A run's summary: an object with its step count (JSON that parses is not enough).
    s.ok = j.is_object() && j.contains("steps") && j.at("steps").is_number();
  } catch (const std::exception&) {
    s.ok = false;
  }
  return s;
}

bool caseDone(const fs::path& dir, const SweepCase& c) {
  if (!c.error.empty()) return false;
  const fs::path run = caseDir(dir, c.study);
  return output::finishedSteps(run) >= 0 && readSummary(run).ok;
}

std::string lastLines(const std::string& text, int n) {
  std::size_t pos = text.size();
  while (pos > 0 && text[pos - 1] == '\n') --pos;
  const std::size_t end = pos;
  for (int k = 0; k < n && pos > 0; ++k) {
    pos = text.rfind('\n', pos - 1);
    if (pos == std::string::npos) {
      pos = 0;
      break;
    }
  }
  if (pos > 0) ++pos;
  return text.substr(pos, end - pos);
}

namespace {

// The id of a parameter point: its cases' id without the seed ("-s<seed>").
std::string pointId(const std::string& caseId) {
  const auto at = caseId.rfind("-s");
  return at == std::string::npos ? caseId : caseId.substr(0, at);
}

// The two tables being built, with their columns.
struct Tables {
  output::CsvWriter all, mean;
};

Tables startTables(const config::Study& study, const std::vector<std::string>& fields,
                   const fs::path& dir) {
  const auto varied = study.variedKeys();
  std::vector<std::string> all{"case", "id", "seed"}, mean{"point", "id"};
  all.insert(all.end(), varied.begin(), varied.end());
  all.insert(all.end(), fields.begin(), fields.end());
  mean.insert(mean.end(), varied.begin(), varied.end());
  mean.push_back("n_seeds");
  for (const auto& f : fields) {
    mean.push_back(f + "_mean");
    mean.push_back(f + "_std");
  }
  return {output::CsvWriter::inMemory(std::move(all), dir / "sweep.csv"),
          output::CsvWriter::inMemory(std::move(mean), dir / "sweep_mean.csv")};
}

// One row of sweep_mean.csv: the point's values and, per result, the mean and the sample
// standard deviation (n - 1) over its seeds: the spread a further seed would show; an
// empty field for one seed (there is no spread to give).
void meanRow(output::CsvWriter& mean, const config::StudyCase& first,
             const std::vector<Summary>& got, const std::vector<std::string>& fields) {
  mean.add(first.point).add(pointId(first.id));
  for (const auto& v : first.values) mean.add(v);
  mean.add(got.size());
  std::vector<double> x(got.size());
  for (const auto& f : fields) {
    for (std::size_t i = 0; i < got.size(); ++i) x[i] = got[i].values.at(f);
    const analysis::SampleStats s = analysis::sampleStats(x);
    mean.add(s.mean);
    if (got.size() > 1)
      mean.add(s.stddev);
    else
      mean.add("");
  }
  mean.endRow();
}

}  // namespace

int aggregate(const config::Study& study, const std::vector<SweepCase>& cases,
              const fs::path& dir) {
  const auto fields = resultFields();
  Tables t = startTables(study, fields, dir);
  int done = 0;
  std::size_t k = 0;
  while (k < cases.size()) {  // cases of one point are consecutive (seeds fastest)
    std::size_t end = k;
    while (end < cases.size() && cases[end].study.point == cases[k].study.point) ++end;
    std::vector<Summary> got;
    for (std::size_t i = k; i < end; ++i) {
      const auto& c = cases[i].study;
      Summary s = caseDone(dir, cases[i]) ? readSummary(caseDir(dir, c)) : Summary{};
      if (!s.ok) continue;
      ++done;
      t.all.add(c.index).add(c.id).add(c.seed);
      for (const auto& v : c.values) t.all.add(v);
      for (const auto& f : fields) t.all.add(s.values.at(f));
      t.all.endRow();
      got.push_back(std::move(s));
    }
    if (!got.empty()) meanRow(t.mean, cases[k].study, got, fields);
    k = end;
  }
  platform::writeFileAtomic(dir / "sweep.csv", t.all.text());
  platform::writeFileAtomic(dir / "sweep_mean.csv", t.mean.text());
  return done;
}

void makeSweepFigures(const config::Study& study, const fs::path& dir) {
  const std::string python = platform::findPython({"matplotlib"});
  const fs::path script = dir / "figures" / "kerf_sweep_figures.py";
  fs::create_directories(script.parent_path());
  platform::writeFileAtomic(script,
                            scripts::kSweepFigures);  // kept: users may adjust and re-run it
  std::string results;
  for (const auto& r : study.plot.results) results += (results.empty() ? "" : ",") + r;
  const platform::ProcessResult r = platform::runProcess(
      {python, script.string(), dir.string(), study.plot.x, study.plot.curves, results});
  if (r.exitCode != 0)
    throw std::runtime_error(
        fmt::format("drawing the sweep figures failed ({} exited with {}):\n{}", python, r.exitCode,
                    lastLines(r.err, 15)));
}

}  // namespace kerf::study
