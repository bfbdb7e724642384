// kerf: micro-level simulation of slurry wire sawing. Entry point of the command line.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <new>
#include <string>
#include <utility>
#include <vector>

#include "command.hpp"
#include "kerf/config/config_toml.hpp"

namespace kerf::app {
namespace {
std::vector<std::pair<int, CommandSetup>>& registry() {
  static std::vector<std::pair<int, CommandSetup>> r;
  return r;
}
}  // namespace

bool registerCommand(int order, CommandSetup setup) {
  registry().emplace_back(order, setup);
  return true;
}

namespace {
/// "" when argv[1] is an option or a command, else the message for an unknown command
/// (CLI11 says only "A subcommand is required" for `kerf runn`).
std::string unknownCommand(const CLI::App& root, int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') return {};
  const std::string typed = argv[1];
  std::vector<std::string> names;
  for (const CLI::App* sub : root.get_subcommands([](const CLI::App*) { return true; })) {
    if (sub->get_name() == typed) return {};
    names.push_back(sub->get_name());
  }
  std::string list, hint;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  if (const std::string near = config::closestName(typed, names); !near.empty())
    hint = " (did you mean '" + near + "'?)";
  return "unknown command '" + typed + "'" + hint + "; commands: " + list +
         " (`kerf --help` says what each does)";
}
}  // namespace
}  // namespace kerf::app

int main(int argc, char** argv) {
  using namespace kerf::app;
  CLI::App root{
      "kerf - 3D DEM simulation of slurry wire sawing (polyhedral SiC grains, "
      "Stokes slurry, indentation-fracture removal)",
      "kerf"};
  root.require_subcommand(1);
  root.set_version_flag("--version", "kerf " KERF_VERSION);  // CMake's project version
  int code = kOk;
  auto& reg = registry();
  std::stable_sort(reg.begin(), reg.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [order, setup] : reg) setup(root, &code);
  if (const std::string unknown = unknownCommand(root, argc, argv); !unknown.empty()) {
    std::fprintf(stderr, "kerf: error: %s\n", unknown.c_str());
    return kBadInput;
  }
  try {
    root.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return root.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return root.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return root.exit(e);
  } catch (const CLI::ParseError& e) {
    root.exit(e);
    return kBadInput;
  } catch (const BadInput& e) {
    std::fprintf(stderr, "kerf: error: %s\n", e.what());
    return kBadInput;
  } catch (const std::bad_alloc&) {
    // The sizes were estimated up front (output::checkRunMemory); what is left is the machine's
    // other load or an estimate too low. Name the keys that set the memory.
    std::fprintf(stderr,
                 "kerf: failed: out of memory (std::bad_alloc). The memory of a run grows with "
                 "grains.count (and grains.debris_volume_fraction), ingot.flank_partitions, "
                 "ingot.front_partitions, ingot.elements_along_wire, process.max_steps, "
                 "output.force_samples and wire.sides (`kerf grains`: --count; `kerf bench`: "
                 "--grains); lower them or "
                 "free memory\n");
    return kFailed;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "kerf: failed: %s\n", e.what());
    return kFailed;
  }
  return code;
}
