#include "kerf/platform/fault.hpp"

#include <signal.h>

#include <cstdlib>
#include <fstream>
#include <string>

namespace kerf::platform {
namespace {

struct FaultPlan {
  long killAt = 0;     // 0: no kill by count
  std::string prefix;  // "": no kill by name
  std::string trace;   // "": no trace
  long events = 0;
  FaultPlan() {
    if (const char* t = std::getenv("KERF_FAULT_TRACE")) trace = t;
    if (const char* n = std::getenv("KERF_FAULT_KILL_AT")) killAt = std::strtol(n, nullptr, 10);
    if (const char* p = std::getenv("KERF_FAULT_KILL_ON")) prefix = p;
  }
};

}  // namespace

void faultPoint(const std::filesystem::path& file) {
  static FaultPlan plan;  // the environment, read once
  if (plan.killAt <= 0 && plan.prefix.empty() && plan.trace.empty()) return;
  ++plan.events;
  if (!plan.trace.empty())
    std::ofstream(plan.trace, std::ios::app) << file.filename().string() << "\n";
  const bool byCount = plan.killAt > 0 && plan.events == plan.killAt;
  const bool byName = !plan.prefix.empty() && file.filename().string().rfind(plan.prefix, 0) == 0;
  if (byCount || byName) ::raise(SIGKILL);
}

}  // namespace kerf::platform
