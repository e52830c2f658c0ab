// The mapper command as a user runs it: exit codes, messages on stderr,
// results on stdout, and no output lost on failure.
#include <filesystem>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "shared/util/file.h"
#include "tests/helpers/run_command.h"
#include "tests/helpers/temp_dir.h"
#include "tools/sim/sample_model.h"

namespace bimodal {
namespace {

using ::testing::HasSubstr;
using testing::RunProjectCommand;

// A copy of the COLMAP text model `from` at `to` with its camera centres on
// one straight line: each image's TY and TZ (fields 6 and 7 of its first
// line, IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME) are made the same. The
// sample's cameras share one rotation, so only their jitter across the
// street goes.
void WriteStraightModel(const std::string& from, const std::string& to) {
  std::filesystem::copy(from, to, std::filesystem::copy_options::recursive);
  std::istringstream in(ReadFileToString(from + "/images.txt"));
  std::string out;
  std::string line;
  bool pose_line = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] != '#') {
      if (pose_line) {
        std::istringstream words(line);
        std::vector<std::string> fields{std::istream_iterator<std::string>(words), {}};
        fields.at(6) = "1.6";
        fields.at(7) = "0";
        line.clear();
        for (const std::string& field : fields) line += (line.empty() ? "" : " ") + field;
      }
      pose_line = !pose_line;
    }
    out += line + "\n";
  }
  testing::WriteTextFile(to + "/images.txt", out);
}

class MapperCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SampleOptions options;
    options.scene.num_cameras = 4;
    options.scene.num_points = 60;
    WriteSample(dir_.File("sample"), options);
  }

  std::string Import(const std::string& extra) {
    return dir_.File("sample/model") + " -o " + dir_.File("out.map") + " " + extra;
  }

  testing::TempDir dir_;
};

TEST_F(MapperCommandTest, HelpAndVersionSucceed) {
  const auto help = RunProjectCommand("mapper", "--help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_THAT(help.out, HasSubstr("import-colmap"));
  EXPECT_THAT(help.out, HasSubstr("Exit codes"));
  EXPECT_EQ(RunProjectCommand("mapper", "import-colmap --help").exit_code, 0);
  EXPECT_EQ(RunProjectCommand("mapper", "--version").exit_code, 0);
}

TEST_F(MapperCommandTest, ImportsExportsAndSummarises) {
  const auto import = RunProjectCommand(
      "mapper",
      "import-colmap " + Import("--geotags " + dir_.File("sample/geotags.csv") +
                                " --origin 43.4723,-80.5449,330 --pcd " + dir_.File("out") +
                                " --geojson " + dir_.File("out.geojson")));
  ASSERT_EQ(import.exit_code, 0) << import.err;
  EXPECT_THAT(import.err, HasSubstr("attached 4 of 4 geotags"));
  for (const char* name : {"out.map", "out-landmarks.pcd", "out-keyframes.pcd", "out.geojson"}) {
    EXPECT_TRUE(std::filesystem::exists(dir_.File(name))) << name;
  }
  const auto info = RunProjectCommand("mapper", "info " + dir_.File("out.map"));
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const auto summary = nlohmann::json::parse(info.out);
  EXPECT_EQ(summary["key_frames"]["count"], 4);
  EXPECT_EQ(summary["landmarks"]["count"], 60);
  const auto exported = RunProjectCommand(
      "mapper", "export " + dir_.File("out.map") + " --colmap " + dir_.File("colmap"));
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  EXPECT_TRUE(std::filesystem::exists(dir_.File("colmap/images.txt")));
}

TEST_F(MapperCommandTest, BadCommandLineIsExitTwo) {
  EXPECT_EQ(RunProjectCommand("mapper", "").exit_code, 2);
  EXPECT_EQ(RunProjectCommand("mapper", "frobnicate").exit_code, 2);
  EXPECT_EQ(RunProjectCommand("mapper", "import-colmap " + dir_.File("sample/model")).exit_code,
            2);  // -o missing
}

TEST_F(MapperCommandTest, BadInputIsExitThreeAndKeepsTheOldMap) {
  WriteFileAtomically(dir_.File("out.map"), "previous map");
  testing::WriteTextFile(dir_.File("bad.csv"), "image,lat,lon\nframe-0000.png,95,-80\n");
  const auto result =
      RunProjectCommand("mapper", "import-colmap " + Import("--geotags " + dir_.File("bad.csv")));
  EXPECT_EQ(result.exit_code, 3);
  EXPECT_THAT(result.err, HasSubstr("bad.csv:2: field 'lat'"));
  EXPECT_EQ(ReadFileToString(dir_.File("out.map")), "previous map");
}

// The outputs are checked before the map is written: a bad export path must
// not cost the map that the run would have replaced.
TEST_F(MapperCommandTest, BadExportPathsKeepTheOldMap) {
  WriteFileAtomically(dir_.File("out.map"), "previous map");
  const auto no_origin =
      RunProjectCommand("mapper", "import-colmap " + Import("--geojson " + dir_.File("x.geojson")));
  EXPECT_EQ(no_origin.exit_code, 5);
  EXPECT_THAT(no_origin.err, HasSubstr("geo-registered"));
  const auto no_folder =
      RunProjectCommand("mapper", "import-colmap " + Import("--pcd " + dir_.File("missing/x")));
  EXPECT_EQ(no_folder.exit_code, 4);
  EXPECT_EQ(ReadFileToString(dir_.File("out.map")), "previous map");
  EXPECT_FALSE(std::filesystem::exists(dir_.File("x.geojson")));
}

TEST_F(MapperCommandTest, SameInputsGiveTheSameMapBytes) {
  const std::string origin =
      " --origin 43.4723,-80.5449,330 --geotags " + dir_.File("sample/geotags.csv");
  ASSERT_EQ(RunProjectCommand("mapper", "import-colmap " + Import(origin)).exit_code, 0);
  const std::string first = ReadFileToString(dir_.File("out.map"));
  ASSERT_EQ(RunProjectCommand("mapper", "import-colmap " + Import(origin)).exit_code, 0);
  EXPECT_EQ(ReadFileToString(dir_.File("out.map")), first);
}

TEST_F(MapperCommandTest, CommonFlagsWorkAfterTheSubcommand) {
  const auto quiet = RunProjectCommand("mapper", "import-colmap " + Import("-q"));
  EXPECT_EQ(quiet.exit_code, 0) << quiet.err;
  EXPECT_EQ(quiet.err, "");
  const auto info = RunProjectCommand("mapper", "info --log-level error " + dir_.File("out.map"));
  EXPECT_EQ(info.exit_code, 0) << info.err;
}

TEST_F(MapperCommandTest, EmptyModelIsRefused) {
  std::filesystem::create_directory(dir_.File("empty"));
  for (const char* name : {"cameras.txt", "images.txt", "points3D.txt"}) {
    testing::WriteTextFile(dir_.File(std::string("empty/") + name), "# nothing\n");
  }
  const auto result = RunProjectCommand(
      "mapper", "import-colmap " + dir_.File("empty") + " -o " + dir_.File("empty.map"));
  EXPECT_EQ(result.exit_code, 3);
  EXPECT_THAT(result.err, HasSubstr("no images"));
  EXPECT_FALSE(std::filesystem::exists(dir_.File("empty.map")));
}

TEST_F(MapperCommandTest, ColmapExportIntoANewFolderWithATrailingSlash) {
  ASSERT_EQ(RunProjectCommand("mapper", "import-colmap " + Import("")).exit_code, 0);
  const auto result = RunProjectCommand(
      "mapper", "export " + dir_.File("out.map") + " --colmap " + dir_.File("fresh/"));
  EXPECT_EQ(result.exit_code, 0) << result.err;
  EXPECT_TRUE(std::filesystem::exists(dir_.File("fresh/points3D.txt")));
}

// Image names are bytes; one that is not UTF-8 must not break JSON output.
TEST_F(MapperCommandTest, NonUtf8NamesDoNotBreakTheSummary) {
  const std::string images = ReadFileToString(dir_.File("sample/model/images.txt"));
  std::string latin1 = images;
  const std::string name = "frame-0000.png";
  latin1.replace(latin1.find(name), name.size(), "fr\xe9me-0.png");
  WriteFileAtomically(dir_.File("sample/model/images.txt"), latin1);
  ASSERT_EQ(RunProjectCommand("mapper", "import-colmap " + Import("")).exit_code, 0);
  const auto info = RunProjectCommand("mapper", "info " + dir_.File("out.map"));
  EXPECT_EQ(info.exit_code, 0) << info.err;
  EXPECT_TRUE(nlohmann::json::accept(info.out)) << info.out;
}

TEST_F(MapperCommandTest, MissingFilesAndFoldersAreExitFour) {
  const auto missing_model = RunProjectCommand(
      "mapper", "import-colmap " + dir_.File("absent") + " -o " + dir_.File("out.map"));
  EXPECT_EQ(missing_model.exit_code, 4);
  EXPECT_THAT(missing_model.err, HasSubstr("absent"));
  const auto missing_folder = RunProjectCommand(
      "mapper", "import-colmap " + dir_.File("sample/model") + " -o " + dir_.File("no/x.map"));
  EXPECT_EQ(missing_folder.exit_code, 4);
  EXPECT_THAT(missing_folder.err, HasSubstr("does not exist"));
}

TEST_F(MapperCommandTest, CorruptMapIsExitThreeAndOptionErrorsExitFive) {
  ASSERT_EQ(RunProjectCommand("mapper", "import-colmap " + Import("")).exit_code, 0);
  std::string bytes = ReadFileToString(dir_.File("out.map"));
  bytes[bytes.size() / 2] ^= 0x20;
  WriteFileAtomically(dir_.File("corrupt.map"), bytes);
  const auto corrupt = RunProjectCommand("mapper", "info " + dir_.File("corrupt.map"));
  EXPECT_EQ(corrupt.exit_code, 3);
  EXPECT_THAT(corrupt.err, HasSubstr("checksum"));
  EXPECT_EQ(corrupt.out, "");
  // GeoJSON needs a geo-registered map; nothing is written.
  const auto geojson = RunProjectCommand(
      "mapper", "export " + dir_.File("out.map") + " --geojson " + dir_.File("t.geojson"));
  EXPECT_EQ(geojson.exit_code, 5);
  EXPECT_FALSE(std::filesystem::exists(dir_.File("t.geojson")));
  EXPECT_EQ(RunProjectCommand("mapper", "import-colmap " + Import("--origin 91,0")).exit_code, 5);
}

// Common camera centres on a straight line leave the similarity's rotation
// about it unobservable: the alignment is refused as bad input (exit 3),
// saying so, and nothing is written.
TEST_F(MapperCommandTest, AlignToAStraightTrackIsRefusedPlainly) {
  ASSERT_EQ(RunProjectCommand("mapper", "import-colmap " + Import("")).exit_code, 0);
  const std::string align =
      "align " + dir_.File("out.map") + " -o " + dir_.File("aligned.map") + " --reference ";
  const auto aligned = RunProjectCommand("mapper", align + dir_.File("sample/model"));
  ASSERT_EQ(aligned.exit_code, 0) << aligned.err;
  EXPECT_EQ(nlohmann::json::parse(aligned.out)["inliers"], 4);
  std::filesystem::remove(dir_.File("aligned.map"));

  WriteStraightModel(dir_.File("sample/model"), dir_.File("straight"));
  const auto straight = RunProjectCommand("mapper", align + dir_.File("straight"));
  EXPECT_EQ(straight.exit_code, 3);
  EXPECT_THAT(straight.err,
              HasSubstr("the 4 common camera centres are collinear in the reference (a straight "
                        "track): the rotation about the track is not observable; give a reference "
                        "with a turn or use geotags"));
  EXPECT_EQ(straight.out, "");
  EXPECT_FALSE(std::filesystem::exists(dir_.File("aligned.map")));
}

}  // namespace
}  // namespace bimodal
