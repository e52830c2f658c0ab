#include "shared/tables/geolocation_json.h"

#include <string>
#include <unordered_set>

#include <gtest/gtest.h>

#include "tests/helpers/expect_input_error.h"
#include "tests/helpers/temp_dir.h"

namespace bimodal {
namespace {

constexpr const char* kRequest = R"({
  "radioType": "gsm",
  "considerIp": false,
  "cellTowers": [
    {"mobileCountryCode": 460, "mobileNetworkCode": 0, "locationAreaCode": 6188,
     "cellId": 26050, "signalStrength": -77, "timingAdvance": 2},
    {"mobileCountryCode": 460, "mobileNetworkCode": 0, "locationAreaCode": 6182,
     "cellId": 41139, "signalStrength": -83.5}
  ]
})";

TEST(GeolocationJson, ParsesShortAndLongIds) {
  const Report short_ids = ParseGeolocationRequest(kRequest, "q.json", CellIdForm::kShort);
  ASSERT_EQ(short_ids.cells.size(), 2u);
  EXPECT_EQ(short_ids.cells[0].cell_id, "6188-26050");
  EXPECT_DOUBLE_EQ(short_ids.cells[0].rss_dbm, -77.0);
  EXPECT_EQ(short_ids.cells[0].timing_advance, 2);
  EXPECT_EQ(short_ids.cells[1].cell_id, "6182-41139");
  EXPECT_DOUBLE_EQ(short_ids.cells[1].rss_dbm, -83.5);
  EXPECT_EQ(short_ids.cells[1].timing_advance, std::nullopt);
  EXPECT_TRUE(short_ids.report_id.empty());

  const Report long_ids = ParseGeolocationRequest(kRequest, "q.json", CellIdForm::kLong);
  EXPECT_EQ(long_ids.cells[0].cell_id, "460-0-6188-26050");
  EXPECT_EQ(long_ids.cells[1].cell_id, "460-0-6182-41139");
}

TEST(GeolocationJson, AutomaticFormFollowsTheCellsTable) {
  const std::unordered_set<std::string> long_table = {"460-0-6188-26050", "460-0-9-9"};
  const Report report = ParseGeolocationRequest(kRequest, "q.json", long_table);
  EXPECT_EQ(report.cells[0].cell_id, "460-0-6188-26050");
  EXPECT_EQ(report.cells[1].cell_id, "6182-41139");  // unknown either way: short
  const std::unordered_set<std::string> short_table = {"6188-26050"};
  EXPECT_EQ(ParseGeolocationRequest(kRequest, "q.json", short_table).cells[0].cell_id,
            "6188-26050");
}

TEST(GeolocationJson, HomeNetworkFillsMissingCodes) {
  const Report report = ParseGeolocationRequest(
      R"({"homeMobileCountryCode": 460, "homeMobileNetworkCode": 1,
          "cellTowers": [{"locationAreaCode": 1, "cellId": 2, "signalStrength": -60}]})",
      "q.json", CellIdForm::kLong);
  EXPECT_EQ(report.cells[0].cell_id, "460-1-1-2");
}

TEST(GeolocationJson, WriteParseRoundTrip) {
  Report report;
  report.report_id = "000042";
  report.track_id = "7";
  report.time_s = 1507627341.183;
  report.cells = {{"460-0-6188-26050", -77.0, 3, 0}, {"460-0-6182-41139", -83.5, {}, 0}};
  GeolocationWriteOptions options;
  options.include_report_fields = true;
  const std::string json = WriteGeolocationRequest(report, options);
  const Report back = ParseGeolocationRequest(json, "w.json", CellIdForm::kLong);
  EXPECT_EQ(back.report_id, "000042");
  EXPECT_EQ(back.track_id, "7");
  EXPECT_EQ(back.time_s, 1507627341.183);
  ASSERT_EQ(back.cells.size(), 2u);
  EXPECT_EQ(back.cells[0].cell_id, "460-0-6188-26050");
  EXPECT_EQ(back.cells[0].rss_dbm, -77.0);
  EXPECT_EQ(back.cells[0].timing_advance, 3);
  EXPECT_EQ(back.cells[1].cell_id, "460-0-6182-41139");
  EXPECT_EQ(back.cells[1].rss_dbm, -83.5);
  // Whole dBm are written as integers, as the APIs document them.
  EXPECT_NE(json.find("\"signalStrength\":-77,"), std::string::npos) << json;
}

TEST(GeolocationJson, WriteShortIdsWithAndWithoutNetwork) {
  Report report;
  report.cells = {{"6188-26050", -77.0, {}, 0}};
  const std::string plain = WriteGeolocationRequest(report);
  EXPECT_EQ(plain.find("mobileCountryCode"), std::string::npos) << plain;
  EXPECT_EQ(plain.find("report_id"), std::string::npos) << plain;
  EXPECT_EQ(ParseGeolocationRequest(plain, "w.json").cells[0].cell_id, "6188-26050");

  GeolocationWriteOptions options;
  options.mobile_country_code = 460;
  options.mobile_network_code = 0;
  options.pretty = true;
  const std::string with_network = WriteGeolocationRequest(report, options);
  EXPECT_EQ(ParseGeolocationRequest(with_network, "w.json", CellIdForm::kLong).cells[0].cell_id,
            "460-0-6188-26050");
}

TEST(GeolocationJson, WriteRefusesUnparsableIds) {
  Report report;
  report.cells = {{"6188-26050", -77.0, {}, 0}, {"cell-A", -70.0, {}, 12}};
  EXPECT_INPUT_ERROR(WriteGeolocationRequest(report, {}, "r.csv"), "r.csv", 12, "cell_id",
                     "'cell-A' is neither");
}

TEST(GeolocationJson, CellIdText) {
  const std::optional<CellGlobalId> short_id = ParseCellId("6188-26050");
  ASSERT_TRUE(short_id.has_value());
  EXPECT_FALSE(short_id->mcc.has_value());
  EXPECT_EQ(short_id->lac, 6188);
  EXPECT_EQ(short_id->cell_id, 26050);
  const std::optional<CellGlobalId> long_id = ParseCellId("460-0-6188-26050");
  ASSERT_TRUE(long_id.has_value());
  EXPECT_EQ(long_id->mcc, 460);
  EXPECT_EQ(long_id->mnc, 0);
  EXPECT_EQ(FormatCellId(*long_id, CellIdForm::kLong), "460-0-6188-26050");
  EXPECT_EQ(FormatCellId(*long_id, CellIdForm::kShort), "6188-26050");
  EXPECT_EQ(FormatCellId(*short_id, CellIdForm::kLong), "");
  for (const char* bad : {"", "6188", "1-2-3", "a-b", "1--2", "-1-2", "1-2-3-4-5", "+1-2"}) {
    EXPECT_FALSE(ParseCellId(bad).has_value()) << bad;
  }
}

TEST(GeolocationJson, MalformedJsonNamesLineAndByte) {
  const std::string text = "{\n  \"cellTowers\": [\n    {\"cellId\": 1,,}\n  ]\n}";
  try {
    ParseGeolocationRequest(text, "bad.json");
    FAIL() << "no InputError";
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), "bad.json");
    EXPECT_EQ(error.line(), 3);
    EXPECT_EQ(error.field().rfind("byte ", 0), 0u) << error.field();
    EXPECT_NE(error.message().find("malformed JSON"), std::string::npos);
  }
}

TEST(GeolocationJson, ANumberBeyondADoubleIsMalformed) {
  // Found by fuzzing: nlohmann throws out_of_range, not parse_error, for it.
  try {
    ParseGeolocationRequest(R"({"cellTowers": [{"signalStrength": -7e99999}]})", "big.json");
    FAIL() << "no InputError";
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), "big.json");
    EXPECT_NE(error.message().find("malformed JSON"), std::string::npos) << error.what();
  }
}

TEST(GeolocationJson, WrongTypesAndValuesNameTheJsonPath) {
  const auto parse = [](const std::string& text) {
    return ParseGeolocationRequest(text, "q.json", CellIdForm::kShort);
  };
  const std::string good = R"({"locationAreaCode": 1, "cellId": 2, "signalStrength": -60})";
  EXPECT_INPUT_ERROR(parse("[]"), "q.json", 0, "", "expected a JSON object");
  EXPECT_INPUT_ERROR(parse("{}"), "q.json", 0, "cellTowers", "missing");
  EXPECT_INPUT_ERROR(parse(R"({"cellTowers": {}})"), "q.json", 0, "cellTowers",
                     "expected an array");
  EXPECT_INPUT_ERROR(parse(R"({"radioType": 3, "cellTowers": []})"), "q.json", 0, "radioType",
                     "expected a string");
  EXPECT_INPUT_ERROR(parse(R"({"cellTowers": [)" + good + R"(, 5]})"), "q.json", 0, "cellTowers[1]",
                     "expected an object");
  EXPECT_INPUT_ERROR(parse(R"({"cellTowers": [)" + good + "," +
                           R"({"locationAreaCode": 1, "cellId": 3, "signalStrength": -70},)" +
                           R"({"locationAreaCode": 1, "cellId": 4, "signalStrength": "-77"}]})"),
                     "q.json", 0, "cellTowers[2].signalStrength", "expected a number, got string");
  EXPECT_INPUT_ERROR(parse(R"({"cellTowers": [{"locationAreaCode": 1, "cellId": 2}]})"), "q.json",
                     0, "cellTowers[0].signalStrength", "missing");
  EXPECT_INPUT_ERROR(
      parse(R"({"cellTowers": [{"locationAreaCode": 1, "cellId": 2, "signalStrength": 20}]})"),
      "q.json", 0, "cellTowers[0].signalStrength", "outside [-150, 0]");
  EXPECT_INPUT_ERROR(
      parse(R"({"cellTowers": [{"locationAreaCode": 1.5, "cellId": 2, "signalStrength": -60}]})"),
      "q.json", 0, "cellTowers[0].locationAreaCode", "expected an integer, got number");
  EXPECT_INPUT_ERROR(
      parse(R"({"cellTowers": [{"locationAreaCode": 1, "cellId": -2, "signalStrength": -60}]})"),
      "q.json", 0, "cellTowers[0].cellId", "non-negative");
  EXPECT_INPUT_ERROR(parse(R"({"cellTowers": [{"cellId": 2, "signalStrength": -60}]})"), "q.json",
                     0, "cellTowers[0].locationAreaCode", "missing");
  EXPECT_INPUT_ERROR(parse(R"({"cellTowers": [)" + good + "," + good + "]}"), "q.json", 0,
                     "cellTowers[1]", "appears twice (also cellTowers[0])");
  EXPECT_INPUT_ERROR(
      ParseGeolocationRequest(R"({"cellTowers": [)" + good + "]}", "q.json", CellIdForm::kLong),
      "q.json", 0, "cellTowers[0].mobileCountryCode", "long cell id form");
}

TEST(GeolocationJson, EmptyTowerListAndFiles) {
  EXPECT_TRUE(ParseGeolocationRequest(R"({"cellTowers": []})", "q.json").cells.empty());
  testing::TempDir dir;
  testing::WriteTextFile(dir.File("q.json"), kRequest);
  const Report report = ReadGeolocationRequestFile(dir.File("q.json"), CellIdForm::kLong);
  EXPECT_EQ(report.cells.size(), 2u);
  EXPECT_THROW(ReadGeolocationRequestFile(dir.File("absent.json")), IoError);
  testing::WriteTextFile(dir.File("empty.json"), "");
  try {
    ReadGeolocationRequestFile(dir.File("empty.json"));
    FAIL() << "an empty request file was accepted";
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), dir.File("empty.json"));
  }
}

}  // namespace
}  // namespace bimodal
