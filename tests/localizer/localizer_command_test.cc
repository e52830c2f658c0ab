#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <opencv2/imgcodecs.hpp>

#include "shared/map/map_file.h"
#include "shared/util/file.h"
#include "tests/helpers/run_command.h"
#include "tests/helpers/temp_dir.h"
#include "tests/helpers/test_data.h"
#include "tools/sim/synthetic_scene.h"

namespace bimodal {
namespace {

using ::testing::HasSubstr;
using testing::RunProjectCommand;

TEST(LocalizerCommandTest, HelpNamesExitCodes) {
  const auto help = RunProjectCommand("localizer", "--help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_THAT(help.out, HasSubstr("Exit codes"));
  EXPECT_EQ(RunProjectCommand("localizer", "inspect --help").exit_code, 0);
}

TEST(LocalizerCommandTest, BadInputsGiveTheirExitCodes) {
  testing::TempDir dir;
  EXPECT_EQ(RunProjectCommand("localizer", "").exit_code, 2);
  EXPECT_EQ(RunProjectCommand("localizer", "inspect").exit_code, 2);
  EXPECT_EQ(RunProjectCommand("localizer", "inspect --duplicate-cells maybe").exit_code, 2);
  const auto missing = RunProjectCommand("localizer", "inspect --cells " + dir.File("none.csv"));
  EXPECT_EQ(missing.exit_code, 4);
  EXPECT_THAT(missing.err, HasSubstr("none.csv"));
  testing::WriteTextFile(dir.File("cells.csv"), "cell_id,lat,lon\na,31,121\nb,31,abc\n");
  const auto bad = RunProjectCommand("localizer", "inspect --cells " + dir.File("cells.csv"));
  EXPECT_EQ(bad.exit_code, 3);
  EXPECT_THAT(bad.err, HasSubstr("cells.csv:3: field 'lon'"));
  EXPECT_EQ(bad.out, "");
}

TEST(LocalizerCommandTest, VisionRefusesBadInputsAndKeepsOutputs) {
  testing::TempDir dir;
  EXPECT_EQ(RunProjectCommand("localizer", "vision --help").exit_code, 0);
  EXPECT_EQ(RunProjectCommand("localizer", "vision shot.jpg").exit_code, 2);  // no --map
  // A map of one camera and nothing else; a shot; a result that must survive.
  Map map;
  map.cameras.push_back({1, DefaultSyntheticCamera()});  // 640 x 480
  WriteMap(dir.File("empty.map"), map);
  cv::Mat image(480, 640, CV_8UC3, cv::Scalar(40, 80, 120));
  ASSERT_TRUE(cv::imwrite(dir.File("shot.png"), image));
  testing::WriteTextFile(dir.File("result.json"), "previous\n");
  const std::string map_arg = " --map " + dir.File("empty.map");
  const std::string keep = " -o " + dir.File("result.json");
  // One shot or a shots CSV, not both; a search centre needs its radius.
  EXPECT_EQ(RunProjectCommand("localizer", "vision" + map_arg).exit_code, 2);
  EXPECT_EQ(RunProjectCommand("localizer",
                              "vision " + dir.File("shot.png") + map_arg + " --search-center 1,2")
                .exit_code,
            2);
  EXPECT_EQ(RunProjectCommand("localizer",
                              "vision " + dir.File("shot.png") + map_arg + " --max-image-size 10")
                .exit_code,
            5);
  const auto no_map = RunProjectCommand(
      "localizer", "vision " + dir.File("shot.png") + " --map " + dir.File("none.map") + keep);
  EXPECT_EQ(no_map.exit_code, 4);
  EXPECT_THAT(no_map.err, HasSubstr("none.map"));
  testing::WriteTextFile(dir.File("broken.jpg"), "not a jpeg");
  const auto broken =
      RunProjectCommand("localizer", "vision " + dir.File("broken.jpg") + map_arg + keep);
  EXPECT_EQ(broken.exit_code, 4);
  EXPECT_THAT(broken.err, HasSubstr("broken.jpg"));
  testing::WriteTextFile(dir.File("shots.csv"), "image,report_id\nshot.png,r1\nmissing.png,r2\n");
  const auto missing =
      RunProjectCommand("localizer", "vision --shots " + dir.File("shots.csv") + map_arg + keep);
  EXPECT_EQ(missing.exit_code, 4);
  EXPECT_THAT(missing.err, HasSubstr("missing.png"));
  EXPECT_EQ(ReadFileToString(dir.File("result.json")), "previous\n");

  // A shot the map cannot place is a result, not an error.
  const auto rejected = RunProjectCommand("localizer", "vision " + dir.File("shot.png") + map_arg);
  ASSERT_EQ(rejected.exit_code, 0) << rejected.err;
  const nlohmann::json result = nlohmann::json::parse(rejected.out);
  EXPECT_EQ(result["vision"]["status"], "rejected");
  EXPECT_FALSE(result["vision"]["reason"].get<std::string>().empty());
  EXPECT_FALSE(result.contains("location"));
  EXPECT_FALSE(result.contains("pose"));
  EXPECT_EQ(result["vision"]["intrinsics_source"], "map");
  EXPECT_EQ(RunProjectCommand("localizer", "vision " + dir.File("shot.png") + map_arg +
                                               " --search-center 1,2 --search-radius -3")
                .exit_code,
            5);
  // The debug picture, even of a rejected shot; a CSV row's bad image names the row.
  const auto debug = RunProjectCommand("localizer", "vision " + dir.File("shot.png") + map_arg +
                                                        " --debug-image " + dir.File("d.png"));
  EXPECT_EQ(debug.exit_code, 0) << debug.err;
  EXPECT_FALSE(cv::imread(dir.File("d.png")).empty());
  EXPECT_THAT(missing.err, HasSubstr("shots.csv:3"));
}

}  // namespace
}  // namespace bimodal
