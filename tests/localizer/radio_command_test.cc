// `localizer radio`, `localizer calibrate` and `evaluate` as a user runs
// them: results per report, the coarse and failed reports, the issue's bad
// inputs (unknown cells, duplicate cells, RSS of +20 dBm or NaN, cells at one
// spot, a cell without a position, a broken model file), exit codes, and
// outputs that a failed run leaves alone.
#include <cmath>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "shared/geodesy/geodesy.h"
#include "shared/tables/csv.h"
#include "shared/util/file.h"
#include "tests/helpers/run_command.h"
#include "tests/helpers/temp_dir.h"

namespace bimodal {
namespace {

using ::testing::HasSubstr;
using testing::RunProjectCommand;

// Four masts about 1 km apart around (31.29 N, 121.21 E). Not on one
// circle: distance ratios to co-circular masts do not change under inversion
// in their circle, so the paper's circles have two exact solutions there.
constexpr const char* kCells =
    "cell_id,lat,lon,height_m\n"
    "a,31.2950,121.2050,30\n"
    "b,31.2950,121.2150,30\n"
    "c,31.2860,121.2050,30\n"
    "d,31.2840,121.2180,30\n";

// Rows "<prefix>,<cell>,<rss>" of the powers the default model (P0 15 dBm,
// n 3.5, masts 30 m above a 1.5 m phone) gives at `phone` (ENU metres about
// the square's centre, 31.2905 N 121.2100 E), without shadowing.
std::string NoiselessRows(const std::string& prefix, const Eigen::Vector3d& phone) {
  const EnuFrame frame(Geodetic{31.2905, 121.2100, 0.0});
  std::string rows;
  for (const auto& [id, lat, lon] : {std::tuple{'a', 31.2950, 121.2050},
                                     {'b', 31.2950, 121.2150},
                                     {'c', 31.2860, 121.2050},
                                     {'d', 31.2840, 121.2180}}) {
    const Eigen::Vector3d offset = phone - frame.ToEnu(Geodetic{lat, lon, 0.0});
    char row[48];
    std::snprintf(row, sizeof(row), ",%c,%.2f\n", id,
                  15.0 - 35.0 * std::log10(std::hypot(offset.head<2>().norm(), 28.5)));
    rows += prefix + row;
  }
  return rows;
}

TEST(RadioCommandTest, PlacesEveryReportAndSaysWhyWhenItCannot) {
  testing::TempDir dir;
  testing::WriteTextFile(dir.File("cells.csv"), kCells);
  // r1: the powers the default model (P0 15 dBm, n 3.5) gives at a phone
  // 300 m north-west of the square's centre, without shadowing.
  const EnuFrame frame(Geodetic{31.2905, 121.2100, 0.0});
  const Eigen::Vector3d phone(-212.0, 212.0, 0.0);
  const std::string r1 = NoiselessRows("r1,t,1", phone);
  const Geodetic phone_position = frame.ToGeodetic(phone);
  testing::WriteTextFile(dir.File("reports.csv"),
                         "report_id,track_id,time_s,cell_id,rss_dbm\n" + r1 +
                             "r2,t,2,a,-80\n"                // one cell: coarse
                             "r3,t,3,x,-70\nr3,t,3,y,-75\n"  // unknown cells: failed
                             "r4,t,4,a,-85\nr4,t,4,zz,-88\nr4,t,4,b,-86\nr4,t,4,c,-90\n");
  const auto run = RunProjectCommand(
      "localizer", "radio -q --cells " + dir.File("cells.csv") + " --reports " +
                       dir.File("reports.csv") + " --methods ml,wnls,circles,strongest,centroid");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::vector<nlohmann::json> results = testing::ParseJsonLines(run.out);
  ASSERT_EQ(results.size(), 4u);
  EXPECT_EQ(results[0]["report_id"], "r1");
  EXPECT_EQ(results[0]["track_id"], "t");
  EXPECT_EQ(results[0]["status"], "ok");
  EXPECT_EQ(results[0]["estimates"].size(), 5u);
  for (const nlohmann::json& estimate : results[0]["estimates"]) {
    EXPECT_EQ(estimate["status"], "ok") << estimate.dump();
    // Inside the masts' square, with a finite positive radius; the
    // model-based ones at the phone, up to the 0.01 dB rounding (metres).
    const double lat = estimate["location"]["lat"].get<double>();
    const double lng = estimate["location"]["lng"].get<double>();
    EXPECT_NEAR(lat, 31.2905, 0.0045) << estimate.dump();
    EXPECT_NEAR(lng, 121.21, 0.005) << estimate.dump();
    const std::string method = estimate["method"];
    if (method == "ml" || method == "wnls" || method == "circles") {
      EXPECT_NEAR(lat, phone_position.lat_deg, 5e-5) << estimate.dump();  // 5 m
      EXPECT_NEAR(lng, phone_position.lon_deg, 5e-5) << estimate.dump();
    }
    EXPECT_GT(estimate["accuracy"].get<double>(), 0.0);
    EXPECT_TRUE(std::isfinite(estimate["accuracy"].get<double>()));
  }
  EXPECT_EQ(results[1]["status"], "coarse");
  EXPECT_THAT(results[1]["reason"].get<std::string>(), HasSubstr("1 known cell"));
  EXPECT_TRUE(results[1].contains("location"));
  EXPECT_EQ(results[2]["status"], "failed");
  EXPECT_THAT(results[2]["reason"].get<std::string>(), HasSubstr("none of the 2 cells"));
  EXPECT_FALSE(results[2].contains("location"));
  EXPECT_EQ(results[3]["radio"]["unknown_cells"], nlohmann::json::array({"zz"}));
  EXPECT_EQ(results[3]["status"], "ok");
}

TEST(RadioCommandTest, CellsAtOneSpotGiveACoarseAnswerNotANan) {
  testing::TempDir dir;
  testing::WriteTextFile(dir.File("cells.csv"),
                         "cell_id,lat,lon\na,31.29,121.21\nb,31.29,121.21\nc,31.29,121.21\n");
  testing::WriteTextFile(dir.File("reports.csv"),
                         "report_id,cell_id,rss_dbm\nr,a,-80\nr,b,-85\nr,c,-90\n");
  const auto run =
      RunProjectCommand("localizer", "radio -q --cells " + dir.File("cells.csv") + " --reports " +
                                         dir.File("reports.csv") + " --methods all");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json result = nlohmann::json::parse(run.out);
  EXPECT_EQ(result["status"], "coarse");
  EXPECT_THAT(result["reason"].get<std::string>(), HasSubstr("one spot"));
  EXPECT_THAT(run.out, ::testing::Not(HasSubstr("null")));  // nlohmann writes NaN as null
  EXPECT_THAT(run.out, ::testing::Not(HasSubstr("nan")));
}

// A report id that is not UTF-8 is the operator's text, not an error: it
// is written with U+FFFD, and every report is placed (results are written
// as they are made, so a refusal halfway would leave half the output).
TEST(RadioCommandTest, ReportIdsThatAreNotUtf8AreWrittenWithReplacements) {
  testing::TempDir dir;
  testing::WriteTextFile(dir.File("cells.csv"), kCells);
  testing::WriteTextFile(dir.File("reports.csv"),
                         "report_id,cell_id,rss_dbm\nr1,a,-70\nr1,b,-80\nr1,c,-85\n"
                         "r\xff,a,-75\nr\xff,b,-70\nr\xff,c,-90\n");
  const auto run = RunProjectCommand("localizer", "radio -q --cells " + dir.File("cells.csv") +
                                                      " --reports " + dir.File("reports.csv"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::vector<nlohmann::json> lines = testing::ParseJsonLines(run.out);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0]["report_id"], "r1");
  EXPECT_EQ(lines[1]["report_id"], "r\xef\xbf\xbd");  // U+FFFD
}

// Masts at the phone's height and powers above the model's mean at 1 m:
// ranges at their floor, no solver failure on stderr, no NaN.
TEST(RadioCommandTest, PowersAboveTheModelsMaximumStayFiniteAndQuiet) {
  testing::TempDir dir;
  testing::WriteTextFile(dir.File("cells.csv"),
                         "cell_id,lat,lon,height_m\na,31.2950,121.2050,1.5\n"
                         "b,31.2950,121.2150,1.5\nc,31.2860,121.2050,1.5\n");
  testing::WriteTextFile(dir.File("reports.csv"),
                         "report_id,cell_id,rss_dbm\nr,a,-40\nr,b,-41\nr,c,-45\n");
  testing::WriteTextFile(dir.File("model.json"),
                         R"({"format": "bimodal-radio-model", "version": 1,
                             "model": "log-distance", "parameters": {"ref_power_dbm": -51}})");
  const auto run =
      RunProjectCommand("localizer", "radio -q --cells " + dir.File("cells.csv") + " --reports " +
                                         dir.File("reports.csv") + " --model " +
                                         dir.File("model.json") + " --methods all");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.err, "");
  EXPECT_THAT(run.out, ::testing::Not(HasSubstr("null")));
  const nlohmann::json result = nlohmann::json::parse(run.out);
  for (const nlohmann::json& estimate : result["estimates"]) {
    ASSERT_TRUE(estimate.contains("accuracy")) << estimate.dump();
    EXPECT_GE(estimate["accuracy"].get<double>(), 1.0) << estimate.dump();
  }
}

TEST(RadioCommandTest, RefusesBadInputAndKeepsTheOutput) {
  testing::TempDir dir;
  testing::WriteTextFile(dir.File("cells.csv"), kCells);
  testing::WriteTextFile(dir.File("result.jsonl"), "previous\n");
  const std::string cells = " --cells " + dir.File("cells.csv");
  const std::string keep = " -o " + dir.File("result.jsonl");
  const auto radio = [&](const std::string& name, const std::string& reports,
                         const std::string& extra = "") {
    testing::WriteTextFile(dir.File(name), reports);
    return RunProjectCommand("localizer",
                             "radio -q" + cells + " --reports " + dir.File(name) + extra + keep);
  };
  // RSS of +20 dBm and NaN: out of range, named by line and field.
  const auto strong = radio("strong.csv", "report_id,cell_id,rss_dbm\nr,a,-80\nr,b,20\n");
  EXPECT_EQ(strong.exit_code, 3);
  EXPECT_THAT(strong.err, HasSubstr("strong.csv:3: field 'rss_dbm'"));
  const auto nan = radio("nan.csv", "report_id,cell_id,rss_dbm\nr,a,nan\n");
  EXPECT_EQ(nan.exit_code, 3);
  EXPECT_THAT(nan.err, HasSubstr("nan.csv:2: field 'rss_dbm'"));
  // A cell twice in one report: refused when asked to, else the first kept.
  const std::string twice = "report_id,cell_id,rss_dbm\nr,a,-80\nr,b,-85\nr,a,-90\nr,c,-88\n";
  const auto rejected = radio("twice.csv", twice, " --duplicate-cells reject");
  EXPECT_EQ(rejected.exit_code, 3);
  EXPECT_THAT(rejected.err, HasSubstr("twice.csv:4"));
  // An occupancy prior with no flat share: a configuration error (exit 5).
  const auto no_flat =
      radio("ok.csv", "report_id,cell_id,rss_dbm\nr,a,-80\n", " --occupancy-flat-share 0");
  EXPECT_EQ(no_flat.exit_code, 5);
  EXPECT_THAT(no_flat.err, HasSubstr("--occupancy-flat-share"));
  // A cell without a position.
  testing::WriteTextFile(dir.File("no_position.csv"), "cell_id,lat,lon\na,31.29,\n");
  const auto no_position =
      RunProjectCommand("localizer", "radio -q --cells " + dir.File("no_position.csv") +
                                         " --reports " + dir.File("twice.csv") + keep);
  EXPECT_EQ(no_position.exit_code, 3);
  EXPECT_THAT(no_position.err, HasSubstr("no_position.csv:2: field 'lon'"));
  // A model file with a misspelt parameter, a bad version, and one missing.
  testing::WriteTextFile(dir.File("model.json"),
                         R"({"format": "bimodal-radio-model", "version": 1,
                             "model": "log-distance", "parameters": {"path_loss_exponnt": 3}})");
  const auto misspelt =
      radio("ok.csv", "report_id,cell_id,rss_dbm\nr,a,-80\n", " --model " + dir.File("model.json"));
  EXPECT_EQ(misspelt.exit_code, 3);
  EXPECT_THAT(misspelt.err, HasSubstr("parameters.path_loss_exponnt"));
  testing::WriteTextFile(
      dir.File("future.json"),
      R"({"format": "bimodal-radio-model", "version": 7, "model": "log-distance"})");
  const auto future = radio("ok.csv", "report_id,cell_id,rss_dbm\nr,a,-80\n",
                            " --model " + dir.File("future.json"));
  EXPECT_EQ(future.exit_code, 3);
  EXPECT_THAT(future.err, HasSubstr("version 7"));
  EXPECT_EQ(
      radio("ok.csv", "report_id,cell_id,rss_dbm\nr,a,-80\n", " --model " + dir.File("none.json"))
          .exit_code,
      4);
  // Usage and range errors.
  EXPECT_EQ(radio("ok.csv", "report_id,cell_id,rss_dbm\nr,a,-80\n", " --methods magic").exit_code,
            2);
  EXPECT_EQ(radio("ok.csv", "report_id,cell_id,rss_dbm\nr,a,-80\n", " --coverage 1.5").exit_code,
            5);
  EXPECT_EQ(RunProjectCommand("localizer", "radio -q" + cells).exit_code, 2);  // no reports
  EXPECT_EQ(ReadFileToString(dir.File("result.jsonl")), "previous\n");
  // The duplicate kept first by default: the run succeeds and writes.
  const auto kept = radio("twice.csv", twice);
  EXPECT_EQ(kept.exit_code, 0) << kept.err;
  EXPECT_THAT(ReadFileToString(dir.File("result.jsonl")), HasSubstr("\"report_id\":\"r\""));
}

TEST(RadioCommandTest, CalibrateAndEvaluateRoundTrip) {
  testing::TempDir dir;
  testing::WriteTextFile(dir.File("cells.csv"), kCells);
  // Reports from an exact log-distance law, P0 -20 dBm at 1 m and n 3: the
  // pooled fit recovers them (sigma 0 up to the rounding of the CSV, and the
  // mean-of-cells frame of the localizer against this one: curvature, mm).
  std::string reports = "report_id,cell_id,rss_dbm\n";
  std::string truth = "report_id,lat,lon\n";
  const double cells[4][2] = {
      {31.2950, 121.2050}, {31.2950, 121.2150}, {31.2860, 121.2050}, {31.2840, 121.2180}};
  const EnuFrame frame(Geodetic{31.2905, 121.2100, 0.0});
  for (int r = 0; r < 12; ++r) {
    const Geodetic phone{31.2870 + 0.0007 * r, 121.2060 + 0.0007 * r, 0.0};
    char row[128];
    std::snprintf(row, sizeof(row), "r%d,%.9f,%.9f\n", r, phone.lat_deg, phone.lon_deg);
    truth += row;
    for (int c = 0; c < 4; ++c) {
      const Eigen::Vector3d offset =
          frame.ToEnu(phone) - frame.ToEnu(Geodetic{cells[c][0], cells[c][1], 0.0});
      const double d = std::hypot(offset.head<2>().norm(), 30.0 - 1.5);
      std::snprintf(row, sizeof(row), "r%d,%c,%.6f\n", r, 'a' + c, -20.0 - 30.0 * std::log10(d));
      reports += row;
    }
  }
  testing::WriteTextFile(dir.File("reports.csv"), reports);
  testing::WriteTextFile(dir.File("truth.csv"), truth);
  const auto calibrate =
      RunProjectCommand("localizer", "calibrate -q --fit ols --cells " + dir.File("cells.csv") +
                                         " --reports " + dir.File("reports.csv") + " --truth " +
                                         dir.File("truth.csv") + " -o " + dir.File("model.json"));
  ASSERT_EQ(calibrate.exit_code, 0) << calibrate.err;
  const nlohmann::json model = nlohmann::json::parse(ReadFileToString(dir.File("model.json")));
  EXPECT_NEAR(model["parameters"]["path_loss_exponent"].get<double>(), 3.0, 0.01);
  EXPECT_NEAR(model["parameters"]["ref_power_dbm"].get<double>(), -20.0, 0.2);
  EXPECT_LT(model["parameters"]["shadowing_sigma_db"].get<double>(), 0.05);
  // With the fitted model, noiseless reports are placed within metres.
  const auto radio = RunProjectCommand(
      "localizer", "radio -q --cells " + dir.File("cells.csv") + " --reports " +
                       dir.File("reports.csv") + " --model " + dir.File("model.json") +
                       " --methods ml,centroid -o " + dir.File("results.jsonl"));
  ASSERT_EQ(radio.exit_code, 0) << radio.err;
  const auto evaluate =
      RunProjectCommand("evaluate", "--json --results " + dir.File("results.jsonl") + " --truth " +
                                        dir.File("truth.csv"));
  ASSERT_EQ(evaluate.exit_code, 0) << evaluate.err;
  const nlohmann::json table = nlohmann::json::parse(evaluate.out);
  ASSERT_EQ(table.size(), 2u);
  EXPECT_EQ(table[0]["method"], "ml");
  EXPECT_EQ(table[0]["n"], 12);
  EXPECT_LT(table[0]["p95_m"].get<double>(), 5.0);
  EXPECT_EQ(table[1]["method"], "centroid");
  EXPECT_GT(table[1]["median_m"].get<double>(), table[0]["median_m"].get<double>());
  // A report with two result lines is refused; a method that placed nothing
  // has no statistics (null), not zeros.
  testing::WriteTextFile(dir.File("twice.jsonl"), ReadFileToString(dir.File("results.jsonl")) +
                                                      ReadFileToString(dir.File("results.jsonl")));
  const auto twice = RunProjectCommand(
      "evaluate", "--results " + dir.File("twice.jsonl") + " --truth " + dir.File("truth.csv"));
  EXPECT_EQ(twice.exit_code, 3);
  EXPECT_THAT(twice.err, HasSubstr("twice.jsonl:13: field 'report_id'"));
  testing::WriteTextFile(dir.File("failed.jsonl"),
                         R"({"report_id": "r0", "status": "failed", "reason": "x"})"
                         "\n");
  const auto failed = RunProjectCommand("evaluate", "--json --results " + dir.File("failed.jsonl") +
                                                        " --truth " + dir.File("truth.csv"));
  ASSERT_EQ(failed.exit_code, 0) << failed.err;
  const nlohmann::json none = nlohmann::json::parse(failed.out);
  EXPECT_EQ(none[0]["failed"], 1);
  EXPECT_TRUE(none[0]["median_m"].is_null());
  EXPECT_TRUE(none[0]["mean_iterations"].is_null());
  // Truth that is not CSV of the right shape: named by line and field.
  testing::WriteTextFile(dir.File("bad_truth.csv"), "report_id,lat,lon\nr0,95,121\n");
  const auto bad = RunProjectCommand("evaluate", "--results " + dir.File("results.jsonl") +
                                                     " --truth " + dir.File("bad_truth.csv"));
  EXPECT_EQ(bad.exit_code, 3);
  EXPECT_THAT(bad.err, HasSubstr("bad_truth.csv:2"));
}

TEST(RadioCommandTest, FingerprintFromDriveTestsPlacesReportsAndRefusesABrokenFile) {
  testing::TempDir dir;
  testing::WriteTextFile(dir.File("cells.csv"), kCells);
  // Three tracks through the square, a report every 20 m, powers from a
  // log-distance law with a ripple per cell (a fingerprint the law cannot
  // give), rounded to 1 dB.
  std::string reports = "report_id,track_id,cell_id,rss_dbm\n";
  std::string truth = "report_id,lat,lon\n";
  const double cells[4][2] = {
      {31.2950, 121.2050}, {31.2950, 121.2150}, {31.2860, 121.2050}, {31.2840, 121.2180}};
  const EnuFrame frame(Geodetic{31.2905, 121.2100, 0.0});
  int id = 0;
  for (int track = 0; track < 3; ++track) {
    for (int i = 0; i < 40; ++i, ++id) {
      const Eigen::Vector3d phone(-400.0 + 20.0 * i, -200.0 + 200.0 * track, 0.0);
      const Geodetic where = frame.ToGeodetic(phone);
      char row[128];
      std::snprintf(row, sizeof(row), "r%d,%.9f,%.9f\n", id, where.lat_deg, where.lon_deg);
      truth += row;
      for (int c = 0; c < 4; ++c) {
        const Eigen::Vector3d offset = phone - frame.ToEnu(Geodetic{cells[c][0], cells[c][1], 0.0});
        const double d = std::hypot(offset.head<2>().norm(), 28.5);
        const double rss = -20.0 - 30.0 * std::log10(d) + 4.0 * std::sin(phone.x() / 60.0 + c);
        std::snprintf(row, sizeof(row), "r%d,%d,%c,%.0f\n", id, track, 'a' + c, rss);
        reports += row;
      }
    }
  }
  testing::WriteTextFile(dir.File("reports.csv"), reports);
  testing::WriteTextFile(dir.File("truth.csv"), truth);
  const std::string inputs =
      " --cells " + dir.File("cells.csv") + " --reports " + dir.File("reports.csv");
  const auto trained =
      RunProjectCommand("localizer", "fingerprint -q" + inputs + " --truth " +
                                         dir.File("truth.csv") + " -o " + dir.File("drive.fp"));
  ASSERT_EQ(trained.exit_code, 0) << trained.err;
  const auto placed = RunProjectCommand(
      "localizer", "radio -q" + inputs + " --fingerprint " + dir.File("drive.fp") +
                       " --methods fingerprint,knn,centroid -o " + dir.File("results.jsonl"));
  ASSERT_EQ(placed.exit_code, 0) << placed.err;
  const auto lines = testing::ParseJsonLines(ReadFileToString(dir.File("results.jsonl")));
  ASSERT_EQ(lines.size(), 120u);
  EXPECT_EQ(lines[0]["estimates"][0]["method"], "fingerprint");
  EXPECT_EQ(lines[0]["estimates"][1]["method"], "knn");
  // In-sample, with four cells: both put the median report on its own track
  // (the tracks are 200 m apart) within three report spacings (60 m).
  const auto evaluate =
      RunProjectCommand("evaluate", "--json --results " + dir.File("results.jsonl") + " --truth " +
                                        dir.File("truth.csv"));
  ASSERT_EQ(evaluate.exit_code, 0) << evaluate.err;
  const nlohmann::json table = nlohmann::json::parse(evaluate.out);
  EXPECT_LT(table[0]["median_m"].get<double>(), 60.0);
  EXPECT_LT(table[1]["median_m"].get<double>(), 60.0);
  EXPECT_LT(table[0]["median_m"].get<double>(), table[2]["median_m"].get<double>());

  // A fingerprint method without a fingerprint: a usage error.
  const auto without = RunProjectCommand("localizer", "radio -q" + inputs + " --methods knn");
  EXPECT_EQ(without.exit_code, 2);
  EXPECT_THAT(without.err, HasSubstr("needs --fingerprint"));
  // A damaged file: refused by its checksum, and the results stay.
  std::string bytes = ReadFileToString(dir.File("drive.fp"));
  bytes[bytes.size() / 2] ^= 0x01;
  testing::WriteTextFile(dir.File("broken.fp"), bytes);
  const std::string before = ReadFileToString(dir.File("results.jsonl"));
  const auto broken = RunProjectCommand(
      "localizer", "radio -q" + inputs + " --fingerprint " + dir.File("broken.fp") +
                       " --methods fingerprint -o " + dir.File("results.jsonl"));
  EXPECT_EQ(broken.exit_code, 3);
  EXPECT_THAT(broken.err, HasSubstr("broken.fp"));
  EXPECT_THAT(broken.err, HasSubstr("checksum mismatch"));
  EXPECT_EQ(ReadFileToString(dir.File("results.jsonl")), before);
}

// `localizer locate` on radio alone (issue 10): single reports and a
// tracked phone, the statuses, and the refusals with their exit codes; a
// failed run leaves an existing result alone.
TEST(RadioCommandTest, LocateFusesReportsAloneAndTracked) {
  testing::TempDir dir;
  testing::WriteTextFile(dir.File("cells.csv"), kCells);
  // A phone walking north at 1 m/s from the square's centre; the powers of
  // the default model without shadowing, one report per 2 s.
  const EnuFrame frame(Geodetic{31.2905, 121.2100, 0.0});
  std::string reports = "report_id,track_id,time_s,cell_id,rss_dbm\n";
  for (int k = 0; k < 10; ++k) {
    reports += NoiselessRows("k" + std::to_string(k) + ",walk," + std::to_string(2 * k),
                             Eigen::Vector3d(0.0, 2.0 * k, 0.0));
  }
  reports += "lost,,,x,-70\n";  // no known cell: failed
  testing::WriteTextFile(dir.File("reports.csv"), reports);
  const std::string inputs =
      " -q --cells " + dir.File("cells.csv") + " --reports " + dir.File("reports.csv");
  for (const std::string mode : {"", " --track"}) {
    const auto run = RunProjectCommand("localizer", "locate" + inputs + mode);
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const std::vector<nlohmann::json> results = testing::ParseJsonLines(run.out);
    ASSERT_EQ(results.size(), 11u) << mode;
    for (int k = 0; k < 10; ++k) {
      const nlohmann::json& r = results[static_cast<size_t>(k)];
      EXPECT_EQ(r["status"], "ok") << mode << r.dump();
      EXPECT_EQ(r["modalities_used"], nlohmann::json::array({"radio"}));
      const Geodetic at{r["location"]["lat"], r["location"]["lng"], 0.0};
      // Noise-free powers: the default model's 6 dB sigma makes a radius of
      // about a hundred metres; the estimate is well inside it.
      const double error = (frame.ToEnu(at) - Eigen::Vector3d(0.0, 2.0 * k, 0.0)).norm();
      EXPECT_LT(error, r["accuracy"].get<double>()) << mode << k;
      EXPECT_GE(r["filter"]["iterations"].get<int>(), 1);
      EXPECT_EQ(r["estimates"][0]["method"], "fused");
      EXPECT_EQ(r["estimates"][0]["iterations"], r["filter"]["iterations"]);
      EXPECT_EQ(r["filter"]["restarted"], mode.empty() || k == 0) << mode << k;
    }
    EXPECT_EQ(results[10]["status"], "failed");
    // evaluate: the mean of the fused fixes' steps; none of these reports
    // came with a shot, so --shots-only scores nothing.
    double steps = 0.0;
    for (int k = 0; k < 10; ++k)
      steps += results[static_cast<size_t>(k)]["filter"]["iterations"].get<int>();
    std::string truth = "report_id,lat,lon\n";
    for (int k = 0; k < 10; ++k) {
      const Geodetic at = frame.ToGeodetic(Eigen::Vector3d(0.0, 2.0 * k, 0.0));
      truth += "k" + std::to_string(k) + "," + std::to_string(at.lat_deg) + "," +
               std::to_string(at.lon_deg) + "\n";
    }
    testing::WriteTextFile(dir.File("truth.csv"), truth);
    testing::WriteTextFile(dir.File("located.jsonl"), run.out);
    const std::string scored =
        "--json --results " + dir.File("located.jsonl") + " --truth " + dir.File("truth.csv");
    const auto table = RunProjectCommand("evaluate", scored);
    ASSERT_EQ(table.exit_code, 0) << table.err;
    const nlohmann::json rows = nlohmann::json::parse(table.out);
    EXPECT_EQ(rows[0]["method"], "fused");
    EXPECT_NEAR(rows[0]["mean_iterations"].get<double>(), steps / 10, 1e-12);
    EXPECT_TRUE(rows[1]["mean_iterations"].is_number());  // the radio fix's solver iterations
    const auto shots = RunProjectCommand("evaluate", scored + " --shots-only");
    ASSERT_EQ(shots.exit_code, 0) << shots.err;
    EXPECT_TRUE(nlohmann::json::parse(shots.out).empty());
    // --per-report: one CSV row per scored estimate, the fused fix's error
    // within its radius (as asserted above).
    const auto rows_csv =
        RunProjectCommand("evaluate", scored + " --per-report " + dir.File("errors.csv"));
    ASSERT_EQ(rows_csv.exit_code, 0) << rows_csv.err;
    const CsvTable errors = ReadCsvFile(dir.File("errors.csv"));
    ASSERT_EQ(errors.num_rows(), 20u);  // 10 reports x (fused, ml)
    EXPECT_EQ(errors.GetString(0, "report_id"), "k0");
    EXPECT_EQ(errors.GetString(0, "method"), "fused");
    EXPECT_LT(errors.GetDouble(0, "error_m"), errors.GetDouble(0, "accuracy_m"));
    // Same seed, same bytes.
    EXPECT_EQ(RunProjectCommand("localizer", "locate" + inputs + mode).out, run.out) << mode;
  }
  // Refusals: exit 2 (command line) and 5 (option out of range); the
  // existing result stays.
  testing::WriteTextFile(dir.File("kept.jsonl"), "kept\n");
  for (const auto& [arguments, code, fragment] :
       {std::tuple<std::string, int, std::string>{"locate -q --reports " + dir.File("reports.csv"),
                                                  2, "reports need --cells"},
        {"locate" + inputs + " --radio-method knn", 2, "needs --fingerprint"},
        {"locate" + inputs + " --radio-method nope", 2, "unknown --radio-method"},
        {"locate" + inputs + " --particles 3", 5, "particles"},
        {"locate" + inputs + " --threshold -1", 5, "error_mean_threshold_m"},
        {"locate" + inputs + " --smooth", 5, "smoothing needs tracking"},
        {"locate" + inputs + " --track --smooth --track-occupancy", 5, "occupancy"},
        {"locate -q --cells " + dir.File("cells.csv"), 2, "give reports"}}) {
    const auto run = RunProjectCommand("localizer", arguments + " -o " + dir.File("kept.jsonl"));
    EXPECT_EQ(run.exit_code, code) << arguments << "\n" << run.err;
    EXPECT_THAT(run.err, HasSubstr(fragment)) << arguments;
    EXPECT_EQ(ReadFileToString(dir.File("kept.jsonl")), "kept\n") << arguments;
  }
}

// `localizer locate --track --smooth`: every report smoothed (its later
// reports weighed in) but a track's last and the last before a gap longer
// than --max-gap, and the forward filter's estimate kept as "filtered",
// exactly the estimate of `--track` alone; same seed, same bytes.
TEST(RadioCommandTest, LocateSmoothsATrack) {
  testing::TempDir dir;
  testing::WriteTextFile(dir.File("cells.csv"), kCells);
  const EnuFrame frame(Geodetic{31.2905, 121.2100, 0.0});
  // A phone walking north at 1 m/s, a report every 2 s, silent for 180 s
  // after the tenth (the default gap is 60 s).
  std::string reports = "report_id,track_id,time_s,cell_id,rss_dbm\n";
  const auto time_of = [](int k) { return k < 10 ? 2 * k : 200 + 2 * k; };
  for (int k = 0; k < 13; ++k) {
    reports += NoiselessRows("k" + std::to_string(k) + ",walk," + std::to_string(time_of(k)),
                             Eigen::Vector3d(0.0, time_of(k), 0.0));
  }
  testing::WriteTextFile(dir.File("reports.csv"), reports);
  const std::string inputs = "locate -q --track --cells " + dir.File("cells.csv") + " --reports " +
                             dir.File("reports.csv");
  const auto run = RunProjectCommand("localizer", inputs + " --smooth");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto plain = RunProjectCommand("localizer", inputs);
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  const std::vector<nlohmann::json> results = testing::ParseJsonLines(run.out);
  const std::vector<nlohmann::json> filtered = testing::ParseJsonLines(plain.out);
  ASSERT_EQ(results.size(), 13u);
  ASSERT_EQ(filtered.size(), 13u);
  int moved = 0;
  for (int k = 0; k < 13; ++k) {
    const nlohmann::json& r = results[static_cast<size_t>(k)];
    const nlohmann::json& f = filtered[static_cast<size_t>(k)];
    EXPECT_EQ(r["status"], "ok") << r.dump();
    EXPECT_EQ(r["filter"]["smoothed"], k != 9 && k != 12) << k;
    EXPECT_EQ(f["filter"]["smoothed"], false) << k;
    EXPECT_EQ(r["estimates"][0]["method"], "fused");
    ASSERT_EQ(r["estimates"][1]["method"], "filtered") << k;
    EXPECT_EQ(r["estimates"][1]["location"], f["location"]) << k;
    EXPECT_EQ(r["estimates"][1]["accuracy"], f["accuracy"]) << k;
    if (k == 9 || k == 12) {
      EXPECT_EQ(r["location"], f["location"]) << k;
    }
    moved += r["location"] != f["location"] ? 1 : 0;
    const Geodetic at{r["location"]["lat"], r["location"]["lng"], 0.0};
    const double error = (frame.ToEnu(at) - Eigen::Vector3d(0.0, time_of(k), 0.0)).norm();
    EXPECT_LT(error, r["accuracy"].get<double>()) << k;
  }
  EXPECT_EQ(moved, 11);
  EXPECT_EQ(RunProjectCommand("localizer", inputs + " --smooth").out, run.out);
}

// crb: four masts at phone height 500 m north, south, east and west of the
// phone, rho 0: the information is 2 b / d^2 per axis, b = (10 n / (sigma
// ln 10))^2 (Patwari et al. 2003), so sqrt(trace(CRB)) = d sigma ln 10 /
// (10 n) = 197.4 m. The central differences of the mean's Jacobian (0.5 m)
// are exact to far below the 0.1% asked. Two cells on one line through the
// phone (n and s) leave the east direction unobservable (failed); a report
// without truth is skipped.
TEST(RadioCommandTest, CramerRaoBoundMatchesTheClosedForm) {
  testing::TempDir dir;
  const EnuFrame frame(Geodetic{31.2905, 121.2100, 0.0});
  std::string cells = "cell_id,lat,lon,height_m\n";
  for (const auto& [id, east, north] :
       {std::tuple{'n', 0.0, 500.0}, {'s', 0.0, -500.0}, {'e', 500.0, 0.0}, {'w', -500.0, 0.0}}) {
    const Geodetic at = frame.ToGeodetic(Eigen::Vector3d(east, north, 0.0));
    char row[64];
    std::snprintf(row, sizeof(row), "%c,%.9f,%.9f,1.5\n", id, at.lat_deg, at.lon_deg);
    cells += row;
  }
  testing::WriteTextFile(dir.File("cells.csv"), cells);
  testing::WriteTextFile(dir.File("model.json"), R"({"format": "bimodal-radio-model",
      "version": 1, "model": "log-distance", "parameters": {"ref_power_dbm": 15,
      "path_loss_exponent": 3.5, "shadowing_sigma_db": 6}, "shadowing_correlation": 0,
      "receiver_height_m": 1.5})");
  testing::WriteTextFile(dir.File("reports.csv"),
                         "report_id,cell_id,rss_dbm\n"
                         "four,n,-80\nfour,s,-81\nfour,e,-79\nfour,w,-82\n"
                         "two,n,-80\ntwo,s,-81\n"
                         "untrue,n,-80\nuntrue,e,-80\nuntrue,w,-80\n");
  char truth[96];
  std::snprintf(truth, sizeof(truth), "report_id,lat,lon\nfour,%.9f,%.9f\ntwo,%.9f,%.9f\n",
                frame.origin().lat_deg, frame.origin().lon_deg, frame.origin().lat_deg,
                frame.origin().lon_deg);
  testing::WriteTextFile(dir.File("truth.csv"), truth);
  const std::string inputs = "--cells " + dir.File("cells.csv") + " --reports " +
                             dir.File("reports.csv") + " --model " + dir.File("model.json") +
                             " --truth " + dir.File("truth.csv");
  const auto run = RunProjectCommand("crb", inputs + " --per-report " + dir.File("crb.csv"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.err, HasSubstr("1 reports have no truth"));
  const nlohmann::json rows = nlohmann::json::parse(run.out);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0]["method"], "crb");
  EXPECT_EQ(rows[0]["n"], 2);
  EXPECT_EQ(rows[0]["placed"], 1);
  EXPECT_EQ(rows[0]["failed"], 1);
  const double expected = 500.0 * 6.0 * std::log(10.0) / 35.0;
  EXPECT_NEAR(rows[0]["median_m"].get<double>(), expected, 1e-3 * expected);
  EXPECT_THAT(ReadFileToString(dir.File("crb.csv")),
              ::testing::StartsWith("report_id,cells,bound_m\nfour,4,197."));
  EXPECT_THAT(ReadFileToString(dir.File("crb.csv")), HasSubstr("\ntwo,2,\n"));
  // A missing model: exit 4, the per-report file left alone.
  testing::WriteTextFile(dir.File("crb.csv"), "previous\n");
  const auto missing = RunProjectCommand(
      "crb", "--cells " + dir.File("cells.csv") + " --reports " + dir.File("reports.csv") +
                 " --model " + dir.File("none.json") + " --truth " + dir.File("truth.csv") +
                 " --per-report " + dir.File("crb.csv"));
  EXPECT_EQ(missing.exit_code, 4) << missing.err;
  EXPECT_THAT(missing.err, HasSubstr("none.json"));
  EXPECT_EQ(ReadFileToString(dir.File("crb.csv")), "previous\n");
}

}  // namespace
}  // namespace bimodal
