// simulate: generates a scenario of the simulation framework (paper, section
// 4): a textured city with a geotagged reference video, query shots, phone
// tracks and cellular measurement reports, written as the files a user would
// bring, with ground truth beside them (see tools/sim/simulate.h).
#include <iostream>
#include <string>
#include <vector>

#include "shared/util/cli.h"
#include "shared/util/error.h"
#include "shared/util/file.h"
#include "shared/util/log.h"
#include "tools/sim/options.h"
#include "tools/sim/simulate.h"

namespace bimodal {
namespace {

int Main(int argc, char** argv) {
  CLI::App app{
      "simulate: writes a simulated scenario (reference video, geotags, intrinsics, cells, "
      "measurement reports, query shots, tracks and ground truth) into FOLDER",
      "simulate"};
  CommonFlags flags;
  AddCommonFlags(app, "simulate", flags);
  std::string folder;
  std::string preset = "sample";
  std::string scenario;
  std::vector<std::string> overrides;
  bool force = false;
  bool print_options = false;
  uint64_t seed = 0;
  app.add_option("folder", folder, "Output folder (its parent must exist)");
  app.add_option("--preset", preset, "sample (one street, about a minute) or city (4 x 4 blocks)")
      ->capture_default_str();
  app.add_option("--scenario", scenario,
                 "JSON file overriding preset fields (the tree of scenario.json)");
  app.add_option("--set", overrides,
                 "Override one field, e.g. --set video.frames=300 (repeatable)");
  app.add_option("--seed", seed, "Random seed (default: the preset's, 1)");
  app.add_flag("--force", force, "Replace FOLDER if it exists and is not empty");
  app.add_flag("--print-options", print_options,
               "Print the effective options as JSON and exit (no FOLDER needed)");
  if (const auto done = ParseCommandLine(app, argc, argv)) return *done;
  return RunCommand("simulate", [&]() {
    flags.Apply();
    SimulationOptions options = PresetOptions(preset);
    if (!scenario.empty()) ApplyScenarioJson(ReadFileToString(scenario), scenario, options);
    for (const std::string& assignment : overrides) ApplyOverride(assignment, options);
    if (app.count("--seed") > 0) options.seed = seed;
    options.Check();
    if (print_options) {
      std::cout << OptionsToJson(options);
      return static_cast<int>(kExitSuccess);
    }
    if (folder.empty()) throw UsageError("FOLDER is required (or --print-options)");
    SimulateRunOptions run;
    run.overwrite = force;
    const SimulationSummary summary = Simulate(options, folder, run);
    LogInfo() << "wrote " << folder << " in " << summary.seconds << " s";
    std::cout << "{\"folder\": \"" << folder << "\", \"frames\": " << summary.frames
              << ", \"frame_rate_hz\": " << summary.frame_rate_hz
              << ", \"route_length_m\": " << summary.route_length_m
              << ", \"geotags\": " << summary.geotags << ", \"shots\": " << summary.shots
              << ", \"occluded_shots\": " << summary.occluded_shots
              << ", \"tracks\": " << summary.tracks << ", \"reports\": " << summary.reports
              << ", \"cells\": " << summary.cells << ", \"quads\": " << summary.quads
              << ", \"facades\": " << summary.facades << ", \"landmarks\": " << summary.landmarks
              << ", \"photo_textures\": " << summary.photo_textures
              << ", \"bytes\": " << summary.bytes << ", \"seconds\": " << summary.seconds << "}\n";
    return static_cast<int>(kExitSuccess);
  });
}

}  // namespace
}  // namespace bimodal

int main(int argc, char** argv) { return bimodal::Main(argc, argv); }
