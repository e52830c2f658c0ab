// The bad-input corpus (issue 12): for every command, broken inputs as
// operators' networks and users produce them, each with the exit code and a
// fragment of the message it must give (the file, and the line and field
// where there are lines), and, for every refusal, the check that an existing
// output at the command's output path is left exactly as it was. Cases that
// are valid input though odd (a report of one cell, an all-black shot) are in
// the table too, with exit code 0 and a fragment of their result.
#include <unistd.h>

#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "shared/camera/intrinsics_io.h"
#include "shared/map/colmap_io.h"
#include "shared/map/map_file.h"
#include "shared/util/file.h"
#include "tests/helpers/run_command.h"
#include "tests/helpers/temp_dir.h"
#include "tools/sim/sample_model.h"
#include "tools/sim/synthetic_scene.h"

namespace bimodal {
namespace {

using ::testing::HasSubstr;

struct BadInputCase {
  std::string name;     // the test's name
  std::string command;  // mapper, localizer, simulate, evaluate, crossval
  // Arguments; {d} is the corpus folder, {o} the output path, which holds
  // kPrevious before the run and must still hold it after a refusal.
  std::string arguments;
  int exit_code;
  std::string fragment;  // in stderr for a refusal, in stdout for exit 0
};

std::ostream& operator<<(std::ostream& out, const BadInputCase& c) { return out << c.name; }

constexpr const char* kPrevious = "the previous result, which a failed run must not touch\n";

std::string Expand(std::string text, const std::string& folder, const std::string& output) {
  for (const auto& [key, value] : {std::pair<std::string, std::string>{"{d}", folder},
                                   std::pair<std::string, std::string>{"{o}", output}}) {
    for (size_t at = text.find(key); at != std::string::npos; at = text.find(key, at)) {
      text.replace(at, key.size(), value);
      at += value.size();
    }
  }
  return text;
}

// Four masts about 1 km apart around (31.29 N, 121.21 E).
constexpr const char* kCells =
    "cell_id,lat,lon,height_m\n"
    "a,31.2950,121.2050,30\n"
    "b,31.2950,121.2150,30\n"
    "c,31.2860,121.2050,30\n"
    "d,31.2840,121.2180,30\n";
constexpr const char* kReports =
    "report_id,cell_id,rss_dbm\n"
    "r1,a,-70\nr1,b,-75\nr1,c,-80\nr1,d,-85\n"
    "r2,b,-72\n";
constexpr const char* kTruth = "report_id,lat,lon\nr1,31.2900,121.2100\nr2,31.2940,121.2140\n";

class BadInputTest : public ::testing::TestWithParam<BadInputCase> {
 protected:
  static void SetUpTestSuite() {
    folder_ = new testing::TempDir();
    const auto file = [](const std::string& name, const std::string& text) {
      testing::WriteTextFile(folder_->File(name), text);
    };
    namespace fs = std::filesystem;

    // Radio tables: valid ones, and each broken in one way.
    file("cells.csv", kCells);
    file("reports.csv", kReports);
    file("truth.csv", kTruth);
    file("empty.csv", "");
    file("cells-columns.csv", "cell_id,latitude,lon\na,31.29,121.2\n");
    file("cells-nan.csv", "cell_id,lat,lon\na,31.29,121.2\nb,nan,121.21\n");
    file("cells-lat91.csv", "cell_id,lat,lon\na,31.29,121.2\nb,91,121.21\n");
    file("cells-duplicate.csv", "cell_id,lat,lon\na,31.29,121.2\nb,31.3,121.21\na,31.28,121.2\n");
    file("reports-nan.csv", "report_id,cell_id,rss_dbm\nr1,a,-70\nr1,b,nan\n");
    // The repeated cell is found by the second read of the file, after r1
    // and r2 were placed: the output must still be kept.
    file("reports-repeat.csv",
         "report_id,cell_id,rss_dbm\nr1,a,-70\nr1,b,-75\nr2,a,-71\nr3,c,-80\nr3,c,-81\n");
    file("reports-inf.csv", "report_id,cell_id,rss_dbm\nr1,a,-70\nr1,b,-inf\n");
    file("reports-columns.csv", "report_id,cell_id,rssi\nr1,a,-70\n");
    file("reports-short.csv", "report_id,cell_id,rss_dbm\nr1,a\n");
    file("truth-lat91.csv", "report_id,lat,lon\nr1,91.5,121.21\nr2,31.29,121.21\n");
    file("truth-columns.csv", "report_id,lon\nr1,121.21\n");
    file("model-broken.json", "{\"kind\": \"log-distance\", \"log_distance\": {");
    file("request-broken.json", "{\"cellTowers\": [{\"cellId\": 1,");
    file("request-strength.json",
         "{\"cellTowers\": [{\"locationAreaCode\": 1, \"cellId\": 2, \"signalStrength\": \"x\"}]}");
    file("results-broken.jsonl", "{\"report_id\": \"r1\", \"lat\": 31.29\n");
    file("results.jsonl",
         "{\"report_id\": \"r1\", \"status\": \"ok\", \"location\": {\"lat\": 31.29, "
         "\"lng\": 121.21}, \"accuracy\": 50}\n");

    // Maps: a valid one (the synthetic street, geo-registered), and broken copies.
    SampleOptions sample;
    sample.scene.num_cameras = 4;
    sample.scene.num_points = 60;
    const SyntheticScene scene = MakeSyntheticScene(sample.scene);
    const Map map = SampleMap(scene, sample.origin);
    WriteMap(folder_->File("map.map"), map);
    const std::string bytes = SerializeMap(map);
    std::string flipped = bytes;
    flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 0x10);
    file("flipped.map", flipped);
    file("truncated.map", bytes.substr(0, bytes.size() / 2));
    file("empty.map", "");
    file("text.map", "this is not a map\n");
    file("newer.map", AssembleMapFile(kMapFormatMajor + 1, 0, SerializeSections(map)));
    WriteColmapText(folder_->File("colmap"), map);
    fs::create_directories(folder_->File("colmap-model"));
    for (const char* name : {"images.txt", "points3D.txt"}) {
      fs::copy_file(folder_->File("colmap/") + name, folder_->File("colmap-model/") + name);
    }
    file("colmap-model/cameras.txt", "1 FISHEYE_X 640 480 500 320 240\n");
    file("geotags-lat91.csv", "frame,lat,lon\n0,91.2,-80.5\n1,43.47,-80.54\n");
    file("geotags-nan.csv", "frame,lat,lon\n0,43.47,nan\n");

    // Intrinsics and images.
    WriteIntrinsics(folder_->File("camera.yml"), scene.camera);  // 640 x 480
    file("camera-nan.yml",
         "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
         "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
         "   data: [ .nan, 0., 319.5, 0., 500., 239.5, 0., 0., 1. ]\n");
    file("camera-missing.yml", "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n");
    fs::create_directories(folder_->File("frames"));
    fs::create_directories(folder_->File("no-images"));
    fs::create_directories(folder_->File("huge-frames"));
    fs::create_directories(folder_->File("broken-frames"));
    fs::create_directories(folder_->File("truncated-frames"));
    const cv::Mat grey(480, 640, CV_8UC3, cv::Scalar(90, 120, 150));
    cv::imwrite(folder_->File("frames/0001.jpg"), grey);
    cv::imwrite(folder_->File("black.jpg"), cv::Mat(480, 640, CV_8UC3, cv::Scalar(0, 0, 0)));
    cv::imwrite(folder_->File("tiny.png"), cv::Mat(1, 1, CV_8UC3, cv::Scalar(0, 0, 0)));
    testing::WriteJpegClaimingSize(folder_->File("frames/0001.jpg"), 20000, 20000,
                                   folder_->File("huge.jpg"));
    fs::copy_file(folder_->File("huge.jpg"), folder_->File("huge-frames/0001.jpg"));
    const std::string jpeg = ReadFileToString(folder_->File("black.jpg"));
    file("truncated.jpg", jpeg.substr(0, jpeg.size() / 3));
    file("truncated-frames/0001.jpg", jpeg.substr(0, jpeg.size() / 3));
    file("broken-frames/0001.jpg", "not a jpeg at all\n");
    file("notimage.jpg", "not a jpeg at all\n");
    file("empty.mp4", "");
    file("text.mp4", "not a video at all\n");
    file("shots-missing.csv", "image,report_id\nblack.jpg,r1\nabsent.jpg,r2\n");
    file("scenario-broken.json", "{\"video\": {\"frames\": ");
  }
  static void TearDownTestSuite() {
    delete folder_;
    folder_ = nullptr;
  }
  static testing::TempDir* folder_;
};

testing::TempDir* BadInputTest::folder_ = nullptr;

TEST_P(BadInputTest, GivesItsExitCodeAndMessageAndKeepsTheOutput) {
  const BadInputCase& c = GetParam();
  const std::string output = folder_->File("output");
  std::filesystem::remove_all(output);
  testing::WriteTextFile(output, kPrevious);
  const std::string arguments = Expand(c.arguments, folder_->path(), output);
  const testing::CommandResult result = testing::RunProjectCommand(c.command, arguments);
  EXPECT_EQ(result.exit_code, c.exit_code) << c.command << " " << arguments << "\n" << result.err;
  if (c.exit_code == 0) {
    EXPECT_THAT(result.out + ReadFileToString(output), HasSubstr(c.fragment));
    return;
  }
  EXPECT_THAT(result.err, HasSubstr(Expand(c.fragment, folder_->path(), output)));
  EXPECT_THAT(result.err, ::testing::Not(HasSubstr("internal error")));
  ASSERT_TRUE(std::filesystem::is_regular_file(output)) << "the output was removed";
  EXPECT_EQ(ReadFileToString(output), kPrevious) << "the output was changed";
}

// clang-format off
const BadInputCase kCases[] = {
  // mapper info / export: maps broken in every way a file breaks.
  {"InfoMissingMap", "mapper", "info {d}/absent.map", 4, "{d}/absent.map"},
  {"InfoEmptyMap", "mapper", "info {d}/empty.map", 3, "{d}/empty.map"},
  {"InfoTextMap", "mapper", "info {d}/text.map", 3, "{d}/text.map"},
  {"InfoTruncatedMap", "mapper", "info {d}/truncated.map", 3, "{d}/truncated.map"},
  {"InfoFlippedByte", "mapper", "info {d}/flipped.map", 3, "{d}/flipped.map"},
  {"InfoNewerFormat", "mapper", "info {d}/newer.map", 3, "{d}/newer.map"},
  {"ExportFlippedByte", "mapper", "export {d}/flipped.map --geojson {o}", 3, "{d}/flipped.map"},
  {"ExportIntoMissingFolder", "mapper", "export {d}/map.map --geojson {d}/absent/track.geojson", 4,
   "{d}/absent"},
  // mapper import-colmap / align: COLMAP models and geotags.
  {"ImportMissingModel", "mapper", "import-colmap {d}/absent -o {o}", 4, "{d}/absent"},
  {"ImportUnknownCameraModel", "mapper", "import-colmap {d}/colmap-model -o {o}", 3,
   "cameras.txt:1"},
  {"ImportGeotagLatitude91", "mapper",
   "import-colmap {d}/colmap -o {o} --geotags {d}/geotags-lat91.csv", 3, "geotags-lat91.csv:2"},
  {"ImportGeotagNan", "mapper", "import-colmap {d}/colmap -o {o} --geotags {d}/geotags-nan.csv", 3,
   "geotags-nan.csv:2"},
  {"ImportIntoMissingFolder", "mapper", "import-colmap {d}/colmap -o {d}/absent/out.map", 4,
   "{d}/absent"},
  {"AlignMissingReference", "mapper", "align {d}/map.map --reference {d}/absent -o {o}", 4,
   "{d}/absent"},
  {"AlignFlippedMap", "mapper", "align {d}/flipped.map --reference {d}/colmap -o {o}", 3,
   "{d}/flipped.map"},
  // mapper match / build: frames.
  {"MatchFolderWithoutImages", "mapper", "match {d}/no-images -o {o}", 3, "no images"},
  {"MatchVideoWithNoFrames", "mapper", "match {d}/empty.mp4 -o {o}", 4, "{d}/empty.mp4"},
  {"MatchTextAsVideo", "mapper", "match {d}/text.mp4 -o {o}", 4, "{d}/text.mp4"},
  {"MatchUndecodableFrame", "mapper", "match {d}/broken-frames -o {o}", 3,
   "broken-frames/0001.jpg"},
  {"MatchTruncatedFrame", "mapper", "match {d}/truncated-frames -o {o}", 3,
   "truncated-frames/0001.jpg"},
  {"MatchHugeFrameHeader", "mapper", "match {d}/huge-frames -o {o}", 3, "20000x20000"},
  {"MatchMaxImagePixelsZero", "mapper", "match {d}/frames --max-image-pixels 0 -o {o}", 5,
   "--max-image-pixels"},
  {"MatchIntrinsicsNan", "mapper", "match {d}/frames --intrinsics {d}/camera-nan.yml -o {o}", 3,
   "camera-nan.yml"},
  {"MatchIntrinsicsWithoutMatrix", "mapper",
   "match {d}/frames --intrinsics {d}/camera-missing.yml -o {o}", 3, "camera_matrix"},
  {"BuildGeotagNan", "mapper", "build {d}/frames --geotags {d}/geotags-nan.csv -o {o}", 3,
   "geotags-nan.csv:2"},
  {"BuildIntoMissingFolder", "mapper", "build {d}/frames -o {d}/absent/out.map", 4, "{d}/absent"},
  // localizer inspect: the radio tables.
  {"CellsMissing", "localizer", "inspect --cells {d}/absent.csv", 4, "{d}/absent.csv"},
  {"CellsEmpty", "localizer", "inspect --cells {d}/empty.csv", 3, "{d}/empty.csv"},
  {"CellsWrongColumns", "localizer", "inspect --cells {d}/cells-columns.csv", 3, "'lat'"},
  {"CellsNan", "localizer", "inspect --cells {d}/cells-nan.csv", 3, "cells-nan.csv:3: field 'lat'"},
  {"CellsLatitude91", "localizer", "inspect --cells {d}/cells-lat91.csv", 3,
   "cells-lat91.csv:3: field 'lat'"},
  {"CellsDuplicateId", "localizer", "inspect --cells {d}/cells-duplicate.csv", 3,
   "cells-duplicate.csv:4: field 'cell_id'"},
  {"ReportsNan", "localizer", "inspect --reports {d}/reports-nan.csv", 3,
   "reports-nan.csv:3: field 'rss_dbm'"},
  {"ReportsInfinite", "localizer", "inspect --reports {d}/reports-inf.csv", 3,
   "reports-inf.csv:3: field 'rss_dbm'"},
  {"ReportsWrongColumns", "localizer", "inspect --reports {d}/reports-columns.csv", 3, "'rss_dbm'"},
  {"ReportsShortRow", "localizer", "inspect --reports {d}/reports-short.csv", 3,
   "reports-short.csv:2"},
  // localizer radio / calibrate / fingerprint.
  {"RadioOneCellIsCoarse", "localizer",
   "radio --cells {d}/cells.csv --reports {d}/reports.csv -o {o}", 0, "\"coarse\""},
  {"RadioBrokenModel", "localizer",
   "radio --cells {d}/cells.csv --reports {d}/reports.csv --model {d}/model-broken.json -o {o}", 3,
   "model-broken.json"},
  {"RadioMapAsFingerprint", "localizer",
   "radio --cells {d}/cells.csv --reports {d}/reports.csv --fingerprint {d}/flipped.map -o {o}", 3,
   "{d}/flipped.map"},
  {"RadioNanReports", "localizer",
   "radio --cells {d}/cells.csv --reports {d}/reports-nan.csv -o {o}", 3, "reports-nan.csv:3"},
  {"RadioRepeatedCellAfterPlacedReports", "localizer",
   "radio --cells {d}/cells.csv --reports {d}/reports-repeat.csv --duplicate-cells reject -o {o}",
   3,
   "reports-repeat.csv:6: field 'cell_id'"},
  {"RadioIntoMissingFolder", "localizer",
   "radio --cells {d}/cells.csv --reports {d}/reports.csv -o {d}/absent/out.jsonl", 4,
   "{d}/absent"},
  {"CalibrateTruthLatitude91", "localizer",
   "calibrate --cells {d}/cells.csv --reports {d}/reports.csv --truth {d}/truth-lat91.csv -o {o}",
   3, "truth-lat91.csv:2: field 'lat'"},
  {"FingerprintTruthWithoutLat", "localizer",
   "fingerprint --cells {d}/cells.csv --reports {d}/reports.csv --truth {d}/truth-columns.csv "
   "-o {o}", 3, "'lat'"},
  // localizer vision: shots.
  {"VisionBlackShotIsRejected", "localizer", "vision {d}/black.jpg --map {d}/map.map -o {o}", 0,
   "\"rejected\""},
  {"VisionOnePixelShot", "localizer", "vision {d}/tiny.png --map {d}/map.map -o {o}", 3,
   "too small"},
  {"VisionHugeShotHeader", "localizer", "vision {d}/huge.jpg --map {d}/map.map -o {o}", 3,
   "20000x20000"},
  {"VisionNotAnImage", "localizer", "vision {d}/notimage.jpg --map {d}/map.map -o {o}", 4,
   "{d}/notimage.jpg"},
  {"VisionTruncatedShot", "localizer", "vision {d}/truncated.jpg --map {d}/map.map -o {o}", 3,
   "the JPEG is truncated"},
  {"VisionFlippedMap", "localizer", "vision {d}/black.jpg --map {d}/flipped.map -o {o}", 3,
   "{d}/flipped.map"},
  {"VisionNewerMap", "localizer", "vision {d}/black.jpg --map {d}/newer.map -o {o}", 3,
   "{d}/newer.map"},
  {"VisionMissingShotOfCsv", "localizer",
   "vision --shots {d}/shots-missing.csv --map {d}/map.map -o {o}", 4, "shots-missing.csv:3"},
  {"VisionIntrinsicsNan", "localizer",
   "vision {d}/black.jpg --map {d}/map.map --intrinsics {d}/camera-nan.yml -o {o}", 3,
   "camera-nan.yml"},
  // localizer locate: geolocation requests and options.
  {"LocateBrokenRequest", "localizer",
   "locate --cells {d}/cells.csv --request {d}/request-broken.json -o {o}", 3,
   "request-broken.json"},
  {"LocateStrengthNotANumber", "localizer",
   "locate --cells {d}/cells.csv --request {d}/request-strength.json -o {o}", 3,
   "signalStrength"},
  {"LocateNoParticles", "localizer",
   "locate --cells {d}/cells.csv --reports {d}/reports.csv --particles 0 -o {o}", 5,
   "particles"},
  // evaluate, simulate.
  {"EvaluateBrokenResults", "evaluate",
   "--results {d}/results-broken.jsonl --truth {d}/truth.csv --per-report {o}", 3,
   "results-broken.jsonl:1"},
  {"EvaluateTruthLatitude91", "evaluate",
   "--results {d}/results.jsonl --truth {d}/truth-lat91.csv --per-report {o}", 3,
   "truth-lat91.csv:2"},
  {"SimulateBrokenScenario", "simulate", "--scenario {d}/scenario-broken.json {d}/sim", 3,
   "scenario-broken.json:1"},
  {"SimulateNegativeFrames", "simulate", "{d}/sim --set video.frames=-1", 5, "frames"},
  {"SimulateIntoMissingParent", "simulate", "{d}/absent/sim", 4, "{d}/absent"},
};
// clang-format on

INSTANTIATE_TEST_SUITE_P(Corpus, BadInputTest, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<BadInputCase>& param) {
                           return param.param.name;
                         });

// Every command refuses an output path in a folder it may not write to; as
// root (CI's containers) permissions do not bind, so this case is skipped.
TEST(BadInputPermissionsTest, AReadOnlyOutputFolderIsRefusedAndKept) {
  if (::geteuid() == 0) GTEST_SKIP() << "running as root: a read-only folder is writable";
  testing::TempDir folder;
  testing::WriteTextFile(folder.File("cells.csv"), kCells);
  testing::WriteTextFile(folder.File("reports.csv"), kReports);
  std::filesystem::create_directories(folder.File("ro"));
  testing::WriteTextFile(folder.File("ro/out.jsonl"), kPrevious);
  std::filesystem::permissions(
      folder.File("ro"), std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
  const testing::CommandResult result = testing::RunProjectCommand(
      "localizer", "radio --cells " + folder.File("cells.csv") + " --reports " +
                       folder.File("reports.csv") + " -o " + folder.File("ro/out.jsonl"));
  std::filesystem::permissions(folder.File("ro"), std::filesystem::perms::owner_all);
  EXPECT_EQ(result.exit_code, 4) << result.err;
  EXPECT_THAT(result.err, HasSubstr("ro/out.jsonl"));
  EXPECT_EQ(ReadFileToString(folder.File("ro/out.jsonl")), kPrevious);
}

}  // namespace
}  // namespace bimodal
