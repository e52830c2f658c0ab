// fuzz_seeds FOLDER: writes the fuzz targets' seed corpora, one folder per
// target, from small valid files the project itself writes (issue 12): a map
// and its COLMAP export from the synthetic street, intrinsics in the three
// formats, a simulated drive test's cells, reports, geolocation request and
// fingerprint, a radio model, geotags, shots, a JPEG with a phone's EXIF
// and a PNG, and two short videos (MPEG-4 in MP4, Motion JPEG in AVI). The map and the fingerprint
// without their checksum trailer, as their targets take them. Deterministic: the same files on
// every run.
//
// Exit codes: 0 written, 1 internal error, 2 bad command line, 4 not writable.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "localizer/fingerprint.h"
#include "localizer/radio_training.h"
#include "shared/camera/intrinsics_io.h"
#include "shared/map/colmap_io.h"
#include "shared/map/map_file.h"
#include "shared/radio/model_file.h"
#include "shared/tables/geolocation_json.h"
#include "shared/util/command.h"
#include "shared/util/file.h"
#include "shared/util/random.h"
#include "tests/fuzz/fuzz_support.h"
#include "tools/sim/exif_writer.h"
#include "tools/sim/radio_sim.h"
#include "tools/sim/sample_model.h"

namespace bimodal {
namespace {

namespace fs = std::filesystem;

class SeedFolder {
 public:
  explicit SeedFolder(fs::path root) : root_(std::move(root)) {}
  // <root>/<target>/<name>, the target's folder created.
  std::string Path(const std::string& target, const std::string& name) const {
    fs::create_directories(root_ / target);
    return (root_ / target / name).string();
  }
  void Write(const std::string& target, const std::string& name, std::string_view bytes) const {
    WriteFileAtomically(Path(target, name), bytes);
  }

 private:
  fs::path root_;
};

// The synthetic street (3 cameras, 24 points) as a map, its COLMAP export
// (the three files joined by form feeds, as colmap_text_fuzzer splits them),
// its intrinsics and its geotags.
void WriteVisionSeeds(const SeedFolder& seeds) {
  SampleOptions options;
  options.scene.num_cameras = 3;
  options.scene.num_points = 24;
  const SyntheticScene scene = MakeSyntheticScene(options.scene);
  const Map map = SampleMap(scene, options.origin);
  seeds.Write("map_file", "sample.map", fuzz::WithoutChecksumTrailer(SerializeMap(map)));

  const std::string colmap = seeds.Path("colmap_text", "model");
  WriteColmapText(colmap, map);
  std::string joined;
  for (const char* name : {"cameras.txt", "images.txt", "points3D.txt"}) {
    if (!joined.empty()) joined += '\f';
    joined += ReadFileToString(colmap + "/" + name);
  }
  fs::remove_all(colmap);
  seeds.Write("colmap_text", "sample.txt", joined);

  for (const char* extension : {"yml", "json", "xml"}) {
    WriteIntrinsics(seeds.Path("intrinsics", std::string("camera.") + extension), scene.camera);
  }

  const std::string sample = seeds.Path("geotags_csv", "sample");
  WriteSample(sample, options);
  seeds.Write("geotags_csv", "geotags.csv", ReadFileToString(sample + "/geotags.csv"));
  fs::remove_all(sample);

  seeds.Write("shots_csv", "shots.csv",
              "image,report_id,track_id,time_s\nshots/0000.jpg,r0,,\nshots/0001.jpg,r1,t1,12.5\n");
  // As tools/simulate writes them (truth/truth.csv, truth/occlusion.csv).
  seeds.Write("truth_csv", "truth.csv",
              "report_id,lat,lon,track_id,time_s\nr0,43.472283554,-80.544768218,,\n"
              "r1,43.472242337,-80.544957481,t1,12.5\n");
  seeds.Write("truth_csv", "occlusion.csv",
              "image,occluded_fraction\nshots/shot_0000.jpg,0.0000\nshots/shot_0001.jpg,0.2500\n");
  // A radio result with its estimates, a fused single-shot result and a
  // failed one, as the localizer writes them (FORMATS.md).
  seeds.Write(
      "eval_results", "results.jsonl",
      R"({"report_id":"r0","location":{"lat":43.4724,"lng":-80.5449},"accuracy":120.5,)"
      R"("estimates":[{"method":"ml","status":"ok","location":{"lat":43.4724,"lng":-80.5449},)"
      R"("accuracy":120.5,"iterations":4},{"method":"centroid","status":"coarse",)"
      R"("location":{"lat":43.4726,"lng":-80.5447},"accuracy":400}]})"
      "\n"
      R"({"report_id":"r1","status":"ok","location":{"lat":43.4725,"lng":-80.545},)"
      R"("accuracy":0.4,"image":"shots/0001.jpg","filter":{"iterations":3}})"
      "\n"
      R"({"report_id":"s0000","status":"failed","reason":"no cell known"})"
      "\n");

  cv::Mat image(48, 64, CV_8UC3);
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) image.at<cv::Vec3b>(y, x) = cv::Vec3b(4 * x, 5 * y, 60);
  }
  std::vector<unsigned char> jpeg, png;
  cv::imencode(".jpg", image, jpeg);
  cv::imencode(".png", image, png);
  Camera camera = scene.camera;
  camera.width = image.cols;
  camera.height = image.rows;
  camera.fx = camera.fy = 50.0;
  const std::vector<unsigned char> tagged = WithCameraExif(jpeg, camera, "seed.jpg");
  seeds.Write("shot_image", "exif.jpg", std::string(tagged.begin(), tagged.end()));
  seeds.Write("shot_image", "plain.png", std::string(png.begin(), png.end()));
}

// A drive test of 4 cells (ids 6188-26050 ...) and 2 tracks of 12 reports over a 200 m square.
// `frames` frames of 48 x 32 moving stripes through OpenCV's FFmpeg writer.
void WriteVideoSeed(const SeedFolder& seeds, const std::string& name, int fourcc, int frames) {
  const std::string path = seeds.Path("video_frames", name);
  cv::VideoWriter writer;
  if (!writer.open(path, cv::CAP_FFMPEG, fourcc, 10.0, cv::Size(48, 32))) {
    throw IoError(path, "cannot write a video (OpenCV's FFmpeg backend)");
  }
  for (int i = 0; i < frames; ++i) {
    cv::Mat image(32, 48, CV_8UC3);
    for (int y = 0; y < image.rows; ++y) {
      for (int x = 0; x < image.cols; ++x) {
        const auto level = static_cast<uint8_t>(((x + 3 * i) / 4 % 2) * 200 + y);
        image.at<cv::Vec3b>(y, x) = cv::Vec3b(level, static_cast<uint8_t>(255 - level), 90);
      }
    }
    writer.write(image);
  }
  writer.release();
}

void WriteVideoSeeds(const SeedFolder& seeds) {
  WriteVideoSeed(seeds, "stripes.mp4", cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 4);
  WriteVideoSeed(seeds, "stripes.avi", cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 3);
}

void WriteRadioSeeds(const SeedFolder& seeds) {
  RadioSimOptions options;
  options.num_cells = 4;
  options.area_min_in_enu = Eigen::Vector2d(-100.0, -100.0);
  options.area_max_in_enu = Eigen::Vector2d(100.0, 100.0);
  options.area_margin_m = 200.0;
  options.min_site_spacing_m = 100.0;
  const EnuFrame frame(Geodetic{31.29, 121.21, 0.0});
  CellLayout layout = MakeCellLayout(options, frame, 7);
  // Ids as GSM gives them, <lac>-<cellId>, so that a geolocation request holds them.
  for (size_t i = 0; i < layout.cells.size(); ++i) {
    layout.cells[i].cell_id = layout.records[i].cell_id = "6188-" + std::to_string(26050 + i);
  }
  const RadioSimulator simulator(layout.cells, std::make_shared<LogDistanceModel>(), options, 11);
  Random random(13);
  std::vector<Report> reports;
  std::vector<TruthRecord> truth;
  for (int track = 0; track < 2; ++track) {
    for (int i = 0; i < 12; ++i) {
      const Eigen::Vector2d position(-90.0 + 15.0 * i, track == 0 ? -40.0 : 40.0);
      const std::string id = std::to_string(track) + "-" + std::to_string(i);
      Report report = simulator.MakeReport(id, position, random);
      if (report.cells.empty()) continue;
      report.track_id = std::to_string(track);
      report.time_s = 2.0 * i;
      reports.push_back(report);
      TruthRecord record;
      record.report_id = id;
      record.position = frame.ToGeodetic(Eigen::Vector3d(position.x(), position.y(), 0.0));
      record.position.alt_m = 0.0;
      truth.push_back(record);
    }
  }
  WriteCellsCsv(seeds.Path("cells_csv", "cells.csv"), layout.records);
  WriteReportsCsv(seeds.Path("reports_csv", "reports.csv"), reports);
  GeolocationWriteOptions request;
  request.mobile_country_code = 460;
  request.mobile_network_code = 0;
  seeds.Write("geolocation_json", "request.json",
              WriteGeolocationRequest(reports.front(), request));
  request.include_report_fields = true;
  request.pretty = true;
  seeds.Write("geolocation_json", "request-pretty.json",
              WriteGeolocationRequest(reports.back(), request));

  RadioModelSpec spec;
  spec.cells[layout.records.front().cell_id].ref_power_dbm = -35.0;
  spec.cells[layout.records.front().cell_id].path_loss_exponent = 3.2;
  seeds.Write("radio_model", "log-distance.json", RadioModelJson(spec));
  spec = RadioModelSpec();
  spec.kind = PropagationKind::kCost231Hata;
  seeds.Write("radio_model", "cost231.json", RadioModelJson(spec));

  const RadioSetup setup(layout.records, RadioModelSpec(), "cells.csv");
  FingerprintOptions fingerprint;
  fingerprint.margin_m = 20.0;
  fingerprint.step_m = 20.0;
  const FingerprintModel model = FingerprintModel::Train(
      setup, MakeTrainingSet(setup, reports, truth, "reports.csv"), fingerprint);
  seeds.Write("fingerprint_model", "drive.fp", fuzz::WithoutChecksumTrailer(model.Serialize()));
}

}  // namespace
}  // namespace bimodal

int main(int argc, char** argv) {
  using namespace bimodal;  // NOLINT(google-build-using-namespace)
  if (argc != 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    std::fprintf(stderr,
                 "Usage: fuzz_seeds FOLDER\nWrites the fuzz targets' seed corpora into "
                 "FOLDER/<target>/.\nExit codes: 0 written, 1 internal error, 2 bad command "
                 "line, 4 not writable.\n");
    return argc == 2 ? kExitSuccess : kExitUsage;
  }
  return RunCommand("fuzz_seeds", [&] {
    const SeedFolder seeds{fs::path(argv[1])};
    WriteVisionSeeds(seeds);
    WriteRadioSeeds(seeds);
    WriteVideoSeeds(seeds);
    return kExitSuccess;
  });
}
