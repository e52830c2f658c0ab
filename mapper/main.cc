// mapper: builds and inspects maps. See `mapper --help` and the README.
#include <iostream>

#include <nlohmann/json.hpp>

#include "mapper/align.h"
#include "mapper/build.h"
#include "mapper/export.h"
#include "mapper/front_end.h"
#include "mapper/import_colmap.h"
#include "shared/map/colmap_io.h"
#include "shared/map/map_file.h"
#include "shared/map/map_summary.h"
#include "shared/util/cli.h"
#include "shared/util/error.h"
#include "shared/util/file.h"

namespace bimodal {
namespace {

void AddExportOptions(CLI::App& command, ExportOptions& options) {
  command.add_option("--pcd", options.pcd_prefix,
                     "Write <prefix>-landmarks.pcd (coloured landmarks) and "
                     "<prefix>-keyframes.pcd (key-frame centres), map frame, metres");
  command.add_option("--colmap", options.colmap_folder,
                     "Write a COLMAP text model (cameras.txt, images.txt, points3D.txt) here");
  command.add_option("--geojson", options.geojson_path,
                     "Write the key-frame track as GeoJSON (geo-registered maps only)");
}

// Options of the front end, shared by `match` and `build`.
void AddFrontEndOptions(CLI::App& command, FrontEndOptions& options) {
  command.add_option("input", options.input, "Video file or folder of images (name order)")
      ->required();
  AddMaxImagePixelsOption(command, options.max_image_pixels);
  command.add_option("--intrinsics", options.intrinsics_path,
                     "Intrinsics file (camera.yml): essential-matrix verification; without it, "
                     "EXIF focal length, else a 60-degree default refined by bundle adjustment");
  command.add_option("--geotags", options.geotags_path,
                     "Geotags CSV (image, frame or time_s key; interpolated between tags); "
                     "without it, an image folder's EXIF GPS");
  command
      .add_option("--min-shared-last", options.key_frames.min_shared_last,
                  "M: points the next key frame shares with the last one")
      ->capture_default_str();
  command
      .add_option("--min-shared-before", options.key_frames.min_shared_before,
                  "N: points it shares with the key frame before that")
      ->capture_default_str();
  command
      .add_option("--patience", options.key_frames.patience,
                  "Stop a key-frame search after this many failing frames (0: search to the end)")
      ->capture_default_str();
  command.add_flag("--every-frame", options.key_frames.every_frame,
                   "Every frame a key frame (image collections with wide baselines already)");
  command
      .add_option("--min-per-cell", options.features.min_per_cell,
                  "SIFT features kept per grid cell where there is texture")
      ->capture_default_str();
  command.add_option("--grid", options.features.grid_rows, "Grid rows = columns (paper: 4)")
      ->capture_default_str();
  command.add_option("--max-features", options.features.max_features, "Features per frame at most")
      ->capture_default_str();
  command
      .add_option("--max-image-size", options.features.max_image_size,
                  "Longest side for detection, pixels (0: full size)")
      ->capture_default_str();
  command
      .add_option("--loop-candidates", options.loop_candidates,
                  "Per key frame, the others nearest by signature that are also matched")
      ->capture_default_str();
  command
      .add_option("--loop-radius", options.loop_radius_m,
                  "Loop candidates of two geotagged key frames lie within this many metres, "
                  "plus 3 times their geotags' combined accuracy (0: no gate)")
      ->capture_default_str();
  command.add_option("--seed", options.verify.seed, "RANSAC seed")->capture_default_str();
}

void PrintWritten(const std::vector<std::string>& written) {
  for (const std::string& path : written) LogInfo() << "wrote " << path;
}

int RunImport(const ImportColmapOptions& options, const std::string& output,
              const ExportOptions& exports) {
  // Every output is checked before any work, and before the map is written:
  // a bad export path must not cost the map it would replace.
  CheckOutputFolder(output);
  CheckExportOutputs(exports, options.origin.has_value());
  ImportColmapReport report;
  const Map map = ImportColmapModel(options, &report);
  LogInfo() << "imported " << map.key_frames.size() << " frames, " << map.cameras.size()
            << " cameras, " << map.landmarks.size() << " landmarks from " << options.model_folder;
  if (!options.geotags_path.empty()) {
    if (report.geotags_attached < report.geotags_read) {
      LogWarning() << "attached " << report.geotags_attached << " of " << report.geotags_read
                   << " geotags of " << options.geotags_path
                   << ": the others name frames the model does not have";
    } else {
      LogInfo() << "attached " << report.geotags_attached << " of " << report.geotags_read
                << " geotags";
    }
  }
  WriteMap(output, map);
  LogInfo() << "wrote " << output;
  PrintWritten(ExportMap(map, exports, output));
  return kExitSuccess;
}

int RunBuildCommand(const BuildOptions& options, const std::string& output,
                    const std::string& report_path, const ExportOptions& exports) {
  // Outputs are checked before the work; the map is written only after a
  // build that succeeded, so a failed run never costs an existing map.
  CheckOutputFolder(output);
  if (!report_path.empty()) CheckOutputFolder(report_path);
  CheckExportOutputs(exports, true);
  const BuildResult result = RunBuild(options);
  // A build whose geo-registration failed keeps its map and report; only
  // the GeoJSON, which needs WGS84, is left out.
  ExportOptions possible = exports;
  if (!result.map.origin && !possible.geojson_path.empty()) {
    LogWarning() << "the map is not geo-registered: " << possible.geojson_path << " not written";
    possible.geojson_path.clear();
  }
  WriteMap(output, result.map);
  LogInfo() << "wrote " << output << ": " << result.map.key_frames.size() << " key frames, "
            << result.map.landmarks.size() << " landmarks";
  if (!report_path.empty()) {
    WriteFileAtomically(report_path, BuildReportJson(result));
    LogInfo() << "wrote " << report_path;
  }
  PrintWritten(ExportMap(result.map, possible, output));
  return kExitSuccess;
}

int RunAlign(const std::string& map_path, const std::string& reference, const std::string& output,
             const AlignOptions& options) {
  CheckOutputFolder(output);
  Map map = ReadMap(map_path);
  const AlignResult result = AlignMap(ReadColmapText(reference), reference, options, &map);
  WriteMap(output, map);
  LogInfo() << "aligned " << result.inliers << " of " << result.common_images << " common images, "
            << result.rms_error << " rms; wrote " << output;
  nlohmann::json out;
  out["common_images"] = result.common_images;
  out["inliers"] = result.inliers;
  out["rms_error"] = result.rms_error;
  out["registration_rms"] = result.registration_rms;
  out["scale"] = result.reference_from_map.scale;
  nlohmann::json residuals = nlohmann::json::object();
  nlohmann::json rotations = nlohmann::json::object();
  for (size_t i = 0; i < result.names.size(); ++i) {
    residuals[result.names[i]] = result.residuals[i];
    rotations[result.names[i]] = result.rotation_errors_deg[i];
  }
  out["residuals"] = residuals;
  out["rotation_errors_deg"] = rotations;
  std::cout << out.dump(2) << "\n";
  return kExitSuccess;
}

int RunExport(const std::string& map_path, const ExportOptions& exports) {
  if (exports.Empty()) throw UsageError("export: give at least one of --pcd, --colmap, --geojson");
  PrintWritten(ExportMap(ReadMap(map_path), exports, map_path));
  return kExitSuccess;
}

int Main(int argc, char** argv) {
  CLI::App app{
      "mapper: builds the geotagged 3D landmark map that the localizer matches "
      "photos against, and inspects and exports maps.",
      "mapper"};
  app.require_subcommand(1);
  CommonFlags flags;
  AddCommonFlags(app, "mapper", flags);

  ImportColmapOptions import_options;
  std::string origin_text;
  std::string import_output;
  ExportOptions import_exports;
  CLI::App* import = app.add_subcommand(
      "import-colmap",
      "Turn a COLMAP text model into a map (optionally geotagged or geo-registered)");
  import
      ->add_option("model", import_options.model_folder,
                   "Folder with cameras.txt, images.txt, points3D.txt")
      ->required();
  import->add_option("-o,--output", import_output, "Map file to write (atomically)")->required();
  import->add_option("--geotags", import_options.geotags_path,
                     "Geotags CSV (image or frame key; lat, lon, optional alt, accuracy_m)");
  import->add_option("--origin", origin_text,
                     "lat,lon[,alt]: the model is ENU metres about this WGS84 point");
  AddExportOptions(*import, import_exports);

  std::string map_path;
  ExportOptions exports;
  CLI::App* export_command =
      app.add_subcommand("export", "Write PCD, COLMAP or GeoJSON from a map");
  export_command->add_option("map", map_path, "Map file")->required();
  AddExportOptions(*export_command, exports);

  CLI::App* info = app.add_subcommand("info", "Print a JSON summary of a map on stdout");
  info->add_option("map", map_path, "Map file")->required();

  FrontEndOptions front;
  std::string match_output;
  CLI::App* match = app.add_subcommand(
      "match",
      "The front end alone: frames -> grid SIFT -> the paper's key frames -> verified matches "
      "between key frames (sequential and loop candidates); JSON on stdout or -o");
  match->add_option("-o,--output", match_output, "JSON file to write (atomically)");
  AddFrontEndOptions(*match, front);

  BuildOptions build_options;
  std::string build_output, build_report, origin_option;
  ExportOptions build_exports;
  CLI::App* build = app.add_subcommand(
      "build",
      "The whole mapper: front end -> incremental SfM with bundle adjustment -> "
      "geo-registration (with geotags) -> every frame posed -> map, report and exports");
  AddFrontEndOptions(*build, build_options.front_end);
  build->add_option("-o,--output", build_output, "Map file to write (atomically)")->required();
  build->add_option("--report", build_report,
                    "Build report JSON (counts, components, geo residuals, frame poses, timings)");
  build->add_option("--origin", origin_option,
                    "lat,lon[,alt]: ENU origin of the map (default: the first geotag)");
  bool no_frames = false;
  build->add_flag("--no-frames", no_frames, "Do not pose the frames that are not key frames");
  AddExportOptions(*build, build_exports);

  AlignOptions align_options;
  std::string align_map, align_reference, align_output, align_origin;
  CLI::App* align = app.add_subcommand(
      "align",
      "Move a map onto a reference COLMAP model (same image names) by a robust similarity, "
      "like COLMAP's model_aligner; residuals as JSON on stdout");
  align->add_option("map", align_map, "Map file")->required();
  align->add_option("--reference", align_reference, "COLMAP text model folder")->required();
  align->add_option("-o,--output", align_output, "Aligned map to write (atomically)")->required();
  align->add_option("--origin", align_origin,
                    "lat,lon[,alt]: the reference is ENU metres about this point (the aligned "
                    "map is then geo-registered)");
  align
      ->add_option("--max-error", align_options.max_error,
                   "RANSAC inlier distance, reference units")
      ->capture_default_str();
  align->add_option("--seed", align_options.seed, "RANSAC seed")->capture_default_str();

  if (const auto done = ParseCommandLine(app, argc, argv)) return *done;
  return RunCommand("mapper", [&]() {
    flags.Apply();
    if (*import) {
      if (!origin_text.empty()) import_options.origin = ParseGeodeticText(origin_text, "--origin");
      return RunImport(import_options, import_output, import_exports);
    }
    if (*export_command) return RunExport(map_path, exports);
    if (*align) {
      if (!align_origin.empty()) align_options.origin = ParseGeodeticText(align_origin, "--origin");
      return RunAlign(align_map, align_reference, align_output, align_options);
    }
    if (*build) {
      build_options.front_end.features.grid_cols = build_options.front_end.features.grid_rows;
      build_options.sfm.seed = build_options.front_end.verify.seed;
      build_options.register_frames = !no_frames;
      if (!origin_option.empty())
        build_options.geo.origin = ParseGeodeticText(origin_option, "--origin");
      return RunBuildCommand(build_options, build_output, build_report, build_exports);
    }
    if (*match) {
      front.features.grid_cols = front.features.grid_rows;
      if (!match_output.empty()) CheckOutputFolder(match_output);
      const std::string json = FrontEndToJson(RunFrontEnd(front));
      if (match_output.empty()) {
        std::cout << json;
      } else {
        WriteFileAtomically(match_output, json);
        LogInfo() << "wrote " << match_output;
      }
      return static_cast<int>(kExitSuccess);
    }
    std::cout << MapSummaryJson(ReadMap(map_path)) << "\n";
    return static_cast<int>(kExitSuccess);
  });
}

}  // namespace
}  // namespace bimodal

int main(int argc, char** argv) { return bimodal::Main(argc, argv); }
