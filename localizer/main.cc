// localizer: places a phone from its measurement reports and/or a photo, in a
// map. `inspect` validates inputs; `vision` places shots by their photo alone
// (the radio and fusion pipelines arrive with their issues).
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "localizer/debug_image.h"
#include "localizer/inputs.h"
#include "localizer/shot.h"
#include "localizer/vision.h"
#include "shared/map/map_file.h"
#include "shared/tables/shots.h"
#include "shared/util/cli.h"
#include "shared/util/error.h"
#include "shared/util/file.h"
#include "shared/util/log.h"
#include "shared/util/progress.h"

namespace bimodal {
namespace {

struct VisionCommand {
  std::string map_path;
  std::string image;
  std::string shots_path;
  std::string intrinsics_path;
  std::string output;
  std::string debug_image;
  std::string frames_folder;
  std::vector<double> search_center;
  double search_radius = 0.0;
  VisionOptions options;
};

void AddVisionCommand(CLI::App& app, VisionCommand& c) {
  CLI::App* vision = app.add_subcommand(
      "vision",
      "Place shots in a map by their photo alone: retrieval, 2D-3D matching, P3P RANSAC, "
      "refinement. One JSON result per shot (JSON Lines for a shots CSV); a shot that cannot "
      "be placed is a result with status \"rejected\" and the reason, not an error. The map is "
      "never changed.");
  vision->add_option("image", c.image, "The shot (JPEG, PNG)");
  vision->add_option("--map", c.map_path, "Map file (from mapper)")->required();
  vision->add_option("--shots", c.shots_path, "Shots CSV: image [, report_id, track_id, time_s]");
  vision->add_option("--intrinsics", c.intrinsics_path,
                     "The shots' intrinsics (OpenCV YAML/JSON); default: EXIF, else the map's "
                     "camera when the aspect ratio agrees, else a 60-degree field of view");
  vision->add_option("-o,--output", c.output, "Result file (written atomically); default stdout");
  vision
      ->add_option("--max-image-size", c.options.max_image_size,
                   "Longest side the shot's features are detected at (0: full size)")
      ->capture_default_str();
  vision
      ->add_option("--search-center", c.search_center,
                   "Restrict retrieval to key frames near x,y (map frame, ENU metres)")
      ->expected(2)
      ->delimiter(',');
  vision->add_option("--search-radius", c.search_radius, "Radius of the search area (metres)");
  vision->add_option("--places", c.options.max_places, "Candidate places tried")
      ->capture_default_str();
  vision->add_option("--min-inliers", c.options.min_inliers, "Fewer inliers reject the fix")
      ->capture_default_str();
  vision
      ->add_option("--max-error", c.options.pose.ransac.max_error,
                   "RANSAC inlier threshold, pixels at the detection size")
      ->capture_default_str();
  vision->add_option("--seed", c.options.seed, "RANSAC seed")->capture_default_str();
  vision->add_option("--debug-image", c.debug_image,
                     "PNG of the shot beside the best key frame with the inlier matches (one "
                     "shot only)");
  vision->add_option("--frames", c.frames_folder,
                     "Folder of the map's key-frame images, for --debug-image");
}

// The shot of a command line or a shots CSV row; errors about the image
// also name the CSV's line.
Shot LoadShotOf(const ShotRecord& record, const VisionCommand& c, const Map& map) {
  if (c.shots_path.empty()) return LoadShot(record.image_path, c.intrinsics_path, map);
  const std::string where = c.shots_path + ":" + std::to_string(record.line) + ", field 'image'";
  try {
    return LoadShot(record.image_path, c.intrinsics_path, map);
  } catch (const IoError& error) {
    throw IoError(where, error.what());
  } catch (const InputError& error) {
    throw InputError(c.shots_path, record.line, "image", error.what());
  }
}

int RunVision(const VisionCommand& c) {
  if (c.image.empty() == c.shots_path.empty()) {
    throw UsageError("vision: give one shot image or --shots CSV, not both");
  }
  if (!c.debug_image.empty() && !c.shots_path.empty()) {
    throw UsageError("vision: --debug-image needs a single shot");
  }
  if (c.search_center.empty() != (c.search_radius == 0.0)) {
    throw UsageError("vision: --search-center and --search-radius go together");
  }
  VisionOptions options = c.options;
  if (!c.search_center.empty()) {
    options.retrieval.search_area =
        SearchArea{{c.search_center[0], c.search_center[1]}, c.search_radius};
  }
  options.Check();
  if (!c.output.empty()) CheckOutputFolder(c.output);
  if (!c.debug_image.empty()) CheckOutputFolder(c.debug_image);
  std::vector<ShotRecord> records;
  if (!c.shots_path.empty()) {
    records = ReadShotsFile(c.shots_path);
  } else {
    ShotRecord record;
    record.image = c.image;
    record.image_path = c.image;
    records.push_back(record);
  }
  const Map map = ReadMap(c.map_path);
  if (!map.origin) LogWarning() << c.map_path << ": not geo-registered; positions in its own frame";
  const VisionLocalizer localizer(map, options, c.map_path);
  std::ostringstream out;
  Progress progress("shots placed", records.size());
  size_t accepted = 0;
  for (const ShotRecord& record : records) {
    const Shot shot = LoadShotOf(record, c, map);
    const VisionResult result = localizer.Localize(shot);
    if (result.accepted) ++accepted;
    const nlohmann::json json =
        VisionResultJson(map, shot, result, c.shots_path.empty() ? nullptr : &record);
    out << (c.shots_path.empty() ? json.dump(2) : json.dump()) << "\n";
    if (!c.debug_image.empty()) {
      WriteVisionDebug(c.debug_image, DrawVisionDebug(map, shot, result, c.frames_folder));
    }
    progress.Advance();
  }
  if (c.output.empty()) {
    std::cout << out.str();
  } else {
    WriteFileAtomically(c.output, out.str());
  }
  LogInfo() << accepted << " of " << records.size() << " shots placed by vision";
  return static_cast<int>(kExitSuccess);
}

int Main(int argc, char** argv) {
  CLI::App app{
      "localizer: finds where a phone user stands from the signal strengths the phone "
      "reports and a photo matched against a map.",
      "localizer"};
  app.require_subcommand(1);
  CommonFlags flags;
  AddCommonFlags(app, "localizer", flags);

  LocalizerInputOptions options;
  std::string duplicate_cells = "first";
  CLI::App* inspect =
      app.add_subcommand("inspect", "Read and cross-check inputs; print a JSON summary on stdout");
  inspect->add_option("--map", options.map_path, "Map file (from mapper)");
  inspect->add_option("--cells", options.cells_path,
                      "Cells CSV: cell_id, lat, lon [, height_m, ref_power_dbm, ...]");
  inspect->add_option("--reports", options.reports_path,
                      "Measurement reports CSV: report_id, cell_id, rss_dbm [, time_s, track_id]");
  inspect->add_option("--request", options.request_path,
                      "One geolocation-API JSON request (radioType, cellTowers)");
  inspect->add_option("--shots", options.shots_path, "Shots CSV: image [, report_id, ...]");
  inspect
      ->add_option("--duplicate-cells", duplicate_cells,
                   "A cell listed twice in one report: 'first' keeps its first row (NMR logs "
                   "repeat the serving cell as a neighbour), 'strongest' the stronger, 'reject' "
                   "refuses the file")
      ->check(CLI::IsMember({"first", "strongest", "reject"}))
      ->capture_default_str();

  VisionCommand vision;
  AddVisionCommand(app, vision);

  if (const auto done = ParseCommandLine(app, argc, argv)) return *done;
  return RunCommand("localizer", [&]() {
    flags.Apply();
    if (app.got_subcommand("vision")) return RunVision(vision);
    options.reports.duplicate_cells = duplicate_cells == "reject" ? DuplicateCells::kReject
                                      : duplicate_cells == "strongest"
                                          ? DuplicateCells::kKeepStrongest
                                          : DuplicateCells::kKeepFirst;
    if (options.map_path.empty() && options.cells_path.empty() && options.reports_path.empty() &&
        options.request_path.empty() && options.shots_path.empty()) {
      throw UsageError(
          "inspect: give at least one of --map, --cells, --reports, --request, --shots");
    }
    std::cout << InputsSummaryJson(LoadLocalizerInputs(options)) << "\n";
    return static_cast<int>(kExitSuccess);
  });
}

}  // namespace
}  // namespace bimodal

int main(int argc, char** argv) { return bimodal::Main(argc, argv); }
