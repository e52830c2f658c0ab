#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "shared/tables/cells.h"
#include "shared/tables/csv.h"
#include "shared/tables/geotags.h"
#include "shared/tables/reports.h"
#include "shared/tables/shots.h"
#include "shared/tables/truth.h"
#include "shared/util/error.h"
#include "tests/helpers/expect_input_error.h"
#include "tests/helpers/temp_dir.h"

namespace bimodal {
namespace {

GeotagTable Geotags(const std::string& text) { return ParseGeotags(ParseCsv(text, "g.csv")); }
std::vector<CellRecord> Cells(const std::string& text) {
  return ParseCells(ParseCsv(text, "c.csv"));
}
std::vector<Report> Reports(const std::string& text) {
  return ParseReports(ParseCsv(text, "r.csv"));
}
std::vector<TruthRecord> Truth(const std::string& text) {
  return ParseTruth(ParseCsv(text, "t.csv"));
}

TEST(Geotags, ImageKeyWithOptionalColumns) {
  const GeotagTable table = Geotags(
      "accuracy_m,lon,image,lat,alt,note\n"
      "10,13.1953888888889,01.jpg,55.6981666666667,37,x\n"
      ",13.1952,02.jpg,55.6982416666667,,\n");
  EXPECT_EQ(table.key, GeotagKey::kImage);
  ASSERT_EQ(table.records.size(), 2u);
  const GeotagRecord& first = table.records[0];
  EXPECT_EQ(first.image, "01.jpg");
  EXPECT_DOUBLE_EQ(first.position.lat_deg, 55.6981666666667);
  EXPECT_DOUBLE_EQ(first.position.lon_deg, 13.1953888888889);
  EXPECT_TRUE(first.has_alt);
  EXPECT_DOUBLE_EQ(first.position.alt_m, 37.0);
  EXPECT_EQ(first.accuracy_m, 10.0);
  EXPECT_EQ(first.line, 2);
  EXPECT_FALSE(table.records[1].has_alt);
  EXPECT_EQ(table.records[1].accuracy_m, std::nullopt);
}

TEST(Geotags, FrameAndTimeKeys) {
  const GeotagTable frames = Geotags("frame,lat,lon\n0,1,2\n7,1,2\n");
  EXPECT_EQ(frames.key, GeotagKey::kFrame);
  EXPECT_EQ(frames.records[1].frame, 7);
  const GeotagTable times = Geotags("lat,lon,time_s\n1,2,0.5\n1,2,1.5\n");
  EXPECT_EQ(times.key, GeotagKey::kTime);
  EXPECT_DOUBLE_EQ(times.records[1].time_s, 1.5);
  // image wins over time_s when both are given.
  EXPECT_EQ(Geotags("time_s,image,lat,lon\n0.5,a.jpg,1,2\n").key, GeotagKey::kImage);
}

TEST(Geotags, BadInputNamesFileLineAndField) {
  EXPECT_INPUT_ERROR(Geotags("image,lat,lon\na.jpg,95,13\n"), "g.csv", 2, "lat", "outside");
  EXPECT_INPUT_ERROR(Geotags("image,lat,lon\na.jpg,55,13\nb.jpg,55,200\n"), "g.csv", 3, "lon",
                     "outside");
  EXPECT_INPUT_ERROR(Geotags("image,lat,lon\na.jpg,nan,13\n"), "g.csv", 2, "lat", "finite");
  EXPECT_INPUT_ERROR(Geotags("image,lat,lon,alt\na.jpg,1,2,inf\n"), "g.csv", 2, "alt", "finite");
  EXPECT_INPUT_ERROR(Geotags("image,lat,lon,accuracy_m\na.jpg,1,2,0\n"), "g.csv", 2, "accuracy_m",
                     "outside (0, inf]");
  EXPECT_INPUT_ERROR(Geotags("frame,lat,lon\n-1,1,2\n"), "g.csv", 2, "frame", "below 0");
  EXPECT_INPUT_ERROR(Geotags("image,lat\na.jpg,1\n"), "g.csv", 1, "lon", "missing column 'lon'");
  EXPECT_INPUT_ERROR(Geotags("name,lat,lon\na.jpg,1,2\n"), "g.csv", 1, "",
                     "expected one of image, frame, time_s");
}

TEST(Geotags, DuplicateKeysNameBothLines) {
  EXPECT_INPUT_ERROR(Geotags("image,lat,lon\na.jpg,1,2\nb.jpg,1,2\na.jpg,1,2\n"), "g.csv", 4,
                     "image", "duplicate image 'a.jpg' (first on line 2)");
  EXPECT_INPUT_ERROR(Geotags("frame,lat,lon\n7,1,2\n07,1,2\n"), "g.csv", 3, "frame",
                     "first on line 2");
  EXPECT_INPUT_ERROR(Geotags("time_s,lat,lon\n1.0,1,2\n1,1,2\n"), "g.csv", 3, "time_s",
                     "first on line 2");
}

TEST(Geotags, HeaderOnlyGivesNoRecords) { EXPECT_TRUE(Geotags("image,lat,lon\n").records.empty()); }

TEST(Cells, AllColumns) {
  const std::vector<CellRecord> cells = Cells(
      "lon,lat,cell_id,height_m,ref_power_dbm,path_loss_exponent,azimuth_deg,beamwidth_deg\r\n"
      "121.2577634,31.2837410, 2188-50872 ,30,-40,3.5,0,360\r\n"
      "121.2161578,31.2967066,5198-1177,,,,,\r\n");
  ASSERT_EQ(cells.size(), 2u);
  EXPECT_EQ(cells[0].cell_id, "2188-50872");
  EXPECT_DOUBLE_EQ(cells[0].position.lat_deg, 31.2837410);
  EXPECT_EQ(cells[0].height_m, 30.0);
  EXPECT_EQ(cells[0].ref_power_dbm, -40.0);
  EXPECT_EQ(cells[0].path_loss_exponent, 3.5);
  EXPECT_EQ(cells[0].azimuth_deg, 0.0);
  EXPECT_EQ(cells[0].beamwidth_deg, 360.0);
  EXPECT_EQ(cells[1].height_m, std::nullopt);
  EXPECT_EQ(cells[1].line, 3);
  EXPECT_EQ(CellIds(cells).count("5198-1177"), 1u);
}

TEST(Cells, BadInputNamesFileLineAndField) {
  EXPECT_INPUT_ERROR(Cells("cell_id,lat,lon\na,1,2\nb,3,4\na,5,6\n"), "c.csv", 4, "cell_id",
                     "duplicate cell_id 'a' on lines 2 and 4");
  EXPECT_INPUT_ERROR(Cells("cell_id,lat,lon,azimuth_deg\na,1,2,360\n"), "c.csv", 2, "azimuth_deg",
                     "[0, 360)");
  EXPECT_INPUT_ERROR(Cells("cell_id,lat,lon,beamwidth_deg\na,1,2,0\n"), "c.csv", 2, "beamwidth_deg",
                     "(0, 360]");
  EXPECT_INPUT_ERROR(Cells("cell_id,lat,lon\n,1,2\n"), "c.csv", 2, "cell_id", "empty value");
  EXPECT_INPUT_ERROR(Cells("cell_id,lat,lon\na,1,abc\n"), "c.csv", 2, "lon", "not a number: 'abc'");
  EXPECT_INPUT_ERROR(Cells("cell_id,lon\n"), "c.csv", 1, "lat", "missing column 'lat'");
  EXPECT_INPUT_ERROR(Cells("cell_id,lat,lon\na,95,2\n"), "c.csv", 2, "lat", "outside");
  EXPECT_INPUT_ERROR(Cells("cell_id,lat,lon\na,nan,2\n"), "c.csv", 2, "lat", "finite");
  EXPECT_INPUT_ERROR(Cells("cell_id,lat,lon,height_m\na,1,2,inf\n"), "c.csv", 2, "height_m",
                     "finite");
}

TEST(Reports, GroupsRowsByReportInFirstAppearanceOrder) {
  const std::vector<Report> reports = Reports(
      "report_id,track_id,time_s,cell_id,rss_dbm,timing_advance\n"
      "000001,0,10.5,6188-26050,-77,3\n"
      "000000,0,8.0,6188-26050,-80,\n"
      "000001,0,10.5,6188-27394,-83,\n"
      "000001,0,10.5,6182-41139,-83.5,\n");
  ASSERT_EQ(reports.size(), 2u);
  const Report& first = reports[0];
  EXPECT_EQ(first.report_id, "000001");  // ids are text: leading zeros kept
  EXPECT_EQ(first.track_id, "0");
  EXPECT_EQ(first.time_s, 10.5);
  EXPECT_EQ(first.line, 2);
  ASSERT_EQ(first.cells.size(), 3u);
  EXPECT_EQ(first.cells[0].cell_id, "6188-26050");
  EXPECT_EQ(first.cells[0].timing_advance, 3);
  EXPECT_EQ(first.cells[1].timing_advance, std::nullopt);
  EXPECT_DOUBLE_EQ(first.cells[2].rss_dbm, -83.5);
  EXPECT_EQ(first.cells[2].line, 5);
  // A one-cell report is valid.
  EXPECT_EQ(reports[1].report_id, "000000");
  EXPECT_EQ(reports[1].cells.size(), 1u);
}

TEST(Reports, OneAndTwoCellReportsWithoutOptionalColumns) {
  const std::vector<Report> reports =
      Reports("cell_id,rss_dbm,report_id\na,-70,r1\nb,-71,r2\nc,-72,r2\n");
  ASSERT_EQ(reports.size(), 2u);
  EXPECT_EQ(reports[0].cells.size(), 1u);
  EXPECT_EQ(reports[1].cells.size(), 2u);
  EXPECT_EQ(reports[1].track_id, std::nullopt);
  EXPECT_EQ(reports[1].time_s, std::nullopt);
}

TEST(Reports, BadInputNamesFileLineAndField) {
  const std::string header = "report_id,cell_id,rss_dbm,time_s,track_id,timing_advance\n";
  EXPECT_INPUT_ERROR(Reports(header + "r1,a,-70,1,t,\nr1,a,-75,1,t,\n"), "r.csv", 3, "cell_id",
                     "cell 'a' appears twice in report 'r1' (first on line 2)");
  EXPECT_INPUT_ERROR(Reports(header + "r1,a,-70,1,t,\nr2,a,-70,2,t,\nr1,b,-75,2,t,\n"), "r.csv", 4,
                     "time_s", "on line 2");
  EXPECT_INPUT_ERROR(Reports(header + "r1,a,-70,1,t,\nr1,b,-75,1,u,\n"), "r.csv", 3, "track_id",
                     "'t' on line 2 but 'u' here");
  EXPECT_INPUT_ERROR(Reports(header + "r1,a,-70,1,t,\nr1,b,-75,,t,\n"), "r.csv", 3, "time_s",
                     "but none here");
  EXPECT_INPUT_ERROR(Reports(header + "r1,a,-200,1,t,\n"), "r.csv", 2, "rss_dbm",
                     "outside [-150, 0]");
  EXPECT_INPUT_ERROR(Reports(header + "r1,a,5,1,t,\n"), "r.csv", 2, "rss_dbm", "outside");
  EXPECT_INPUT_ERROR(Reports(header + "r1,a,nan,1,t,\n"), "r.csv", 2, "rss_dbm", "finite");
  EXPECT_INPUT_ERROR(Reports(header + "r1,a,-70,1,t,-1\n"), "r.csv", 2, "timing_advance",
                     "below 0");
  EXPECT_INPUT_ERROR(Reports("report_id,rss_dbm\n"), "r.csv", 1, "cell_id", "missing column");
}

// A file is read in batches of rows: 140,000 rows (more than two batches)
// give the same reports as the whole table, a report's rows may lie in
// different batches, and an error past the first batch names its line.
TEST(Reports, FilesAreReadInBatchesWithTheSameResult) {
  testing::TempDir dir;
  std::string text = "report_id,cell_id,rss_dbm,time_s\n";
  for (int row = 0; row < 140000; ++row) {
    // Report r is on rows r and r + 70000: far apart, in different batches.
    const int report = row % 70000;
    text += "r" + std::to_string(report) + "," + (row < 70000 ? "a" : "b") + ",-" +
            std::to_string(60 + row % 50) + "," + std::to_string(report) + "\n";
  }
  const std::string path = dir.File("reports.csv");
  testing::WriteTextFile(path, text);
  const std::vector<Report> read = ReadReportsFile(path);
  const std::vector<Report> whole = ParseReports(ParseCsv(text, path));
  ASSERT_EQ(read.size(), 70000u);
  ASSERT_EQ(whole.size(), read.size());
  for (size_t r = 0; r < read.size(); r += 997) {
    EXPECT_EQ(read[r].report_id, whole[r].report_id);
    EXPECT_EQ(read[r].line, whole[r].line);
    ASSERT_EQ(read[r].cells.size(), 2u);
    EXPECT_EQ(read[r].cells[1].line, static_cast<int64_t>(r) + 70002);
    EXPECT_EQ(read[r].cells[1].rss_dbm, whole[r].cells[1].rss_dbm);
  }
  // Report r0 again on the last line, with another time: refused there.
  testing::WriteTextFile(path, text + "r0,c,-70,5\n");
  EXPECT_INPUT_ERROR(ReadReportsFile(path), path, 140002, "time_s", "on line 2");
}

TEST(Reports, RepeatedCellsKeptFirstOrStrongestOnRequest) {
  const std::string text =
      "report_id,cell_id,rss_dbm\n"
      "r1,a,-80\nr1,b,-75\nr1,a,-60\nr2,a,-70\n";
  ReportsOptions options;
  ReportsStats stats;
  options.duplicate_cells = DuplicateCells::kKeepFirst;
  std::vector<Report> reports = ParseReports(ParseCsv(text, "r.csv"), options, &stats);
  ASSERT_EQ(reports[0].cells.size(), 2u);
  EXPECT_EQ(reports[0].cells[0].rss_dbm, -80.0);
  EXPECT_EQ(stats.duplicate_cells_dropped, 1);

  options.duplicate_cells = DuplicateCells::kKeepStrongest;
  reports = ParseReports(ParseCsv(text, "r.csv"), options, &stats);
  ASSERT_EQ(reports[0].cells.size(), 2u);
  EXPECT_EQ(reports[0].cells[0].cell_id, "a");  // keeps its place, takes the stronger row
  EXPECT_EQ(reports[0].cells[0].rss_dbm, -60.0);
  EXPECT_EQ(reports[0].cells[0].line, 4);
  EXPECT_EQ(stats.duplicate_cells_dropped, 1);
  EXPECT_EQ(reports[1].cells.size(), 1u);
}

// The reports of a stream, in the order it hands them on.
std::vector<Report> Streamed(ReportFileStream& stream, ReportsStats* stats = nullptr) {
  std::vector<Report> reports;
  stream.ForEach([&](const Report& report) { reports.push_back(report); }, stats);
  return reports;
}

void ExpectSameReports(const std::vector<Report>& a, const std::vector<Report>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t r = 0; r < a.size(); ++r) {
    EXPECT_EQ(a[r].report_id, b[r].report_id);
    EXPECT_EQ(a[r].track_id, b[r].track_id);
    EXPECT_EQ(a[r].time_s, b[r].time_s);
    EXPECT_EQ(a[r].line, b[r].line);
    ASSERT_EQ(a[r].cells.size(), b[r].cells.size()) << a[r].report_id;
    for (size_t c = 0; c < a[r].cells.size(); ++c) {
      EXPECT_EQ(a[r].cells[c].cell_id, b[r].cells[c].cell_id);
      EXPECT_EQ(a[r].cells[c].rss_dbm, b[r].cells[c].rss_dbm);
      EXPECT_EQ(a[r].cells[c].timing_advance, b[r].cells[c].timing_advance);
      EXPECT_EQ(a[r].cells[c].line, b[r].cells[c].line);
    }
  }
}

// The stream hands on what ReadReportsFile reads, in the same order, for
// adjacent rows, rows spread over the file and across batches (the file of
// FilesAreReadInBatchesWithTheSameResult), and repeated cells kept first.
TEST(ReportFileStream, HandsOnTheReportsReadReportsFileReads) {
  testing::TempDir dir;
  const std::string path = dir.File("reports.csv");
  const std::string header = "report_id,track_id,time_s,cell_id,rss_dbm,timing_advance\n";
  std::string spread = "report_id,cell_id,rss_dbm,time_s\n";
  for (int row = 0; row < 140000; ++row) {
    const int report = row % 70000;
    spread += "r" + std::to_string(report) + "," + (row < 70000 ? "a" : "b") + ",-" +
              std::to_string(60 + row % 50) + "," + std::to_string(report) + "\n";
  }
  const std::vector<std::string> files = {
      header + "1,t,10.5,a,-77,3\n1,t,10.5,b,-83,\n0,t,8,a,-80,\n2,,,c,-90,1\n",
      header + "1,t,10.5,a,-77,3\n0,t,8,a,-80,\n2,,,c,-90,1\n1,t,10.5,b,-83,\n0,t,8,d,-81,\n",
      spread,
      header + "r1,,,a,-80,\nr1,,,b,-75,\nr2,,,a,-70,\nr1,,,a,-60,\n",
  };
  ReportsOptions keep_first;
  keep_first.duplicate_cells = DuplicateCells::kKeepFirst;
  for (size_t f = 0; f < files.size(); ++f) {
    SCOPED_TRACE("file " + std::to_string(f));
    testing::WriteTextFile(path, files[f]);
    const ReportsOptions options = f == 3 ? keep_first : ReportsOptions{};
    ReportsStats read_stats, stream_stats;
    const std::vector<Report> read = ReadReportsFile(path, options, &read_stats);
    ReportFileStream stream(path, options);
    EXPECT_EQ(stream.num_reports(), read.size());
    ExpectSameReports(Streamed(stream, &stream_stats), read);
    EXPECT_EQ(stream_stats.duplicate_cells_dropped, read_stats.duplicate_cells_dropped);
    EXPECT_THROW(stream.ForEach([](const Report&) {}), std::logic_error);
  }
}

// A report is handed on once its last row is read and every report begun
// before it has been: with adjacent rows, the reports before a bad row are
// out before the error; a report whose rows reach past the bad row holds
// back every report after it. Bad values are refused before ForEach, with
// ReadReportsFile's error.
TEST(ReportFileStream, HandsOnEachReportAtItsLastRowInOrder) {
  testing::TempDir dir;
  const std::string path = dir.File("reports.csv");
  const std::string header = "report_id,cell_id,rss_dbm,time_s\n";
  std::vector<std::string> seen;
  const auto record = [&](const Report& report) { seen.push_back(report.report_id); };

  testing::WriteTextFile(path, header + "a,x,-70,1\na,y,-71,1\nb,x,-72,2\nc,x,-73,3\nc,x,-74,3\n");
  ReportFileStream adjacent(path);
  EXPECT_INPUT_ERROR(adjacent.ForEach(record), path, 6, "cell_id", "appears twice in report 'c'");
  EXPECT_EQ(seen, (std::vector<std::string>{"a", "b"}));

  seen.clear();
  testing::WriteTextFile(path, header + "a,x,-70,1\nb,x,-72,2\nb,y,-72,9\na,y,-71,1\n");
  ReportFileStream spread(path);
  EXPECT_INPUT_ERROR(spread.ForEach(record), path, 4, "time_s", "has time_s 2 on line 3");
  EXPECT_TRUE(seen.empty());  // a's last row comes after the error

  testing::WriteTextFile(path, header + "a,x,-70,1\na,y,-200,1\n");
  EXPECT_INPUT_ERROR(ReportFileStream{path}, path, 3, "rss_dbm", "outside [-150, 0]");
  EXPECT_INPUT_ERROR(ReadReportsFile(path), path, 3, "rss_dbm", "outside [-150, 0]");
  testing::WriteTextFile(path, "report_id,rss_dbm\n");
  EXPECT_INPUT_ERROR(ReportFileStream{path}, path, 1, "cell_id", "missing column");
  EXPECT_THROW(ReportFileStream{dir.File("absent.csv")}, IoError);
}

TEST(ReportFileStream, AFileChangedBetweenItsTwoReadsIsAnIoError) {
  testing::TempDir dir;
  const std::string path = dir.File("reports.csv");
  const std::string header = "report_id,cell_id,rss_dbm\n";
  for (const std::string& changed : {header + "a,x,-70\nb,x,-71\n", header + "a,x,-70\n",
                                     header + "a,x,-70\na,y,-70\na,z,-70\n"}) {
    testing::WriteTextFile(path, header + "a,x,-70\na,y,-70\n");
    ReportFileStream stream(path);
    testing::WriteTextFile(path, changed);
    EXPECT_THROW(Streamed(stream), IoError) << changed;
  }
}

TEST(Shots, ImagePathsResolveAgainstTheCsvFolder) {
  testing::TempDir dir;
  const std::string path = dir.File("shots.csv");
  testing::WriteTextFile(path,
                         "image,report_id,time_s\n"
                         "photos/a.jpg,000001,12.5\n"
                         "./b.jpg,,\n"
                         "/abs/c.jpg,000003,\n");
  const std::vector<ShotRecord> shots = ReadShotsFile(path);
  ASSERT_EQ(shots.size(), 3u);
  EXPECT_EQ(shots[0].image, "photos/a.jpg");
  EXPECT_EQ(shots[0].image_path, dir.path() + "/photos/a.jpg");
  EXPECT_EQ(shots[0].report_id, "000001");
  EXPECT_EQ(shots[0].time_s, 12.5);
  EXPECT_EQ(shots[1].image_path, dir.path() + "/b.jpg");
  EXPECT_EQ(shots[1].report_id, std::nullopt);
  EXPECT_EQ(shots[2].image_path, "/abs/c.jpg");
  EXPECT_INPUT_ERROR(ParseShots(ParseCsv("report_id\n1\n", "s.csv"), ""), "s.csv", 1, "image",
                     "missing column");
}

TEST(Truth, ReadsAndRefusesDuplicates) {
  const std::vector<TruthRecord> truth = Truth(
      "report_id,track_id,time_s,lat,lon\n"
      "000000,0,1507627341.183,31.29184524,121.21368387\n");
  ASSERT_EQ(truth.size(), 1u);
  EXPECT_EQ(truth[0].report_id, "000000");
  EXPECT_EQ(truth[0].track_id, "0");
  EXPECT_EQ(truth[0].time_s, 1507627341.183);
  EXPECT_DOUBLE_EQ(truth[0].position.lon_deg, 121.21368387);
  EXPECT_INPUT_ERROR(Truth("report_id,lat,lon\nr,1,2\nr,1,2\n"), "t.csv", 3, "report_id",
                     "duplicate report_id 'r' (first on line 2)");
  EXPECT_INPUT_ERROR(Truth("report_id,lat,lon\nr,-91,2\n"), "t.csv", 2, "lat", "outside");
}

TEST(Occlusion, FractionInUnitInterval) {
  const std::vector<OcclusionRecord> records =
      ParseOcclusion(ParseCsv("image,occluded_fraction\na.jpg,0\nb.jpg,0.25\n", "o.csv"));
  ASSERT_EQ(records.size(), 2u);
  EXPECT_DOUBLE_EQ(records[1].occluded_fraction, 0.25);
  EXPECT_INPUT_ERROR(ParseOcclusion(ParseCsv("image,occluded_fraction\na.jpg,1.5\n", "o.csv")),
                     "o.csv", 2, "occluded_fraction", "outside [0, 1]");
  EXPECT_INPUT_ERROR(
      ParseOcclusion(ParseCsv("image,occluded_fraction\na.jpg,0\na.jpg,1\n", "o.csv")), "o.csv", 3,
      "image", "duplicate image");
}

}  // namespace
}  // namespace bimodal
