// mapper: builds and inspects maps. See `mapper --help` and the README.
#include <iostream>

#include "mapper/export.h"
#include "mapper/front_end.h"
#include "mapper/import_colmap.h"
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
  match->add_option("input", front.input, "Video file or folder of images (name order)")
      ->required();
  match->add_option("-o,--output", match_output, "JSON file to write (atomically)");
  match->add_option("--intrinsics", front.intrinsics_path,
                    "Intrinsics file (camera.yml): essential-matrix verification; without it, "
                    "fundamental/homography");
  match->add_option("--geotags", front.geotags_path,
                    "Geotags CSV (image, frame or time_s key; interpolated between tags); "
                    "without it, an image folder's EXIF GPS");
  match
      ->add_option("--min-shared-last", front.key_frames.min_shared_last,
                   "M: points the next key frame shares with the last one")
      ->capture_default_str();
  match
      ->add_option("--min-shared-before", front.key_frames.min_shared_before,
                   "N: points it shares with the key frame before that")
      ->capture_default_str();
  match
      ->add_option("--patience", front.key_frames.patience,
                   "Stop a key-frame search after this many failing frames (0: search to the end)")
      ->capture_default_str();
  match
      ->add_option("--min-per-cell", front.features.min_per_cell,
                   "SIFT features kept per grid cell where there is texture")
      ->capture_default_str();
  match->add_option("--grid", front.features.grid_rows, "Grid rows = columns (paper: 4)")
      ->capture_default_str();
  match->add_option("--max-features", front.features.max_features, "Features per frame at most")
      ->capture_default_str();
  match
      ->add_option("--max-image-size", front.features.max_image_size,
                   "Longest side for detection, pixels (0: full size)")
      ->capture_default_str();
  match
      ->add_option("--loop-candidates", front.loop_candidates,
                   "Per key frame, the others nearest by signature that are also matched")
      ->capture_default_str();
  match->add_option("--seed", front.verify.seed, "RANSAC seed")->capture_default_str();

  if (const auto done = ParseCommandLine(app, argc, argv)) return *done;
  return RunCommand("mapper", [&]() {
    flags.Apply();
    if (*import) {
      if (!origin_text.empty()) import_options.origin = ParseGeodeticText(origin_text, "--origin");
      return RunImport(import_options, import_output, import_exports);
    }
    if (*export_command) return RunExport(map_path, exports);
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
