#include "shared/tables/csv.h"

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "shared/util/error.h"
#include "shared/util/numbers.h"
#include "tests/helpers/expect_input_error.h"
#include "tests/helpers/temp_dir.h"

namespace bimodal {
namespace {

TEST(Csv, QuotedFieldsHoldCommasQuotesAndLineBreaks) {
  const CsvTable table = ParseCsv(
      "name,note\n"
      "\"Smith, J.\",\"said \"\"hi\"\"\"\n"
      "plain,\"two\nlines\"\n"
      "last,\"\"\n",
      "t.csv");
  ASSERT_EQ(table.num_rows(), 3u);
  EXPECT_EQ(table.GetString(0, "name"), "Smith, J.");
  EXPECT_EQ(table.GetString(0, "note"), "said \"hi\"");
  EXPECT_EQ(table.GetString(1, "note"), "two\nlines");
  EXPECT_EQ(table.GetOptionalString(2, "note"), std::nullopt);
  // A row starts where its first field starts; the line break inside a quote counts.
  EXPECT_EQ(table.line(0), 2);
  EXPECT_EQ(table.line(1), 3);
  EXPECT_EQ(table.line(2), 5);
}

TEST(Csv, CrlfBomBlankLinesAndLeadingComments) {
  const CsvTable table = ParseCsv(
      "\xEF\xBB\xBF# converted from the operator table\r\n"
      "\r\n"
      "a,b\r\n"
      "1,\"x\"\r\n"
      "   \r\n"
      "2,y\r\n"
      "#3,z\r\n",
      "t.csv");
  EXPECT_EQ(table.header_line(), 3);
  ASSERT_EQ(table.num_rows(), 3u);
  EXPECT_EQ(table.GetInt64(0, "a"), 1);
  EXPECT_EQ(table.GetString(0, "b"), "x");
  EXPECT_EQ(table.GetString(1, "b"), "y");
  EXPECT_EQ(table.line(1), 6);
  // After the header '#' is data, not a comment.
  EXPECT_EQ(table.GetString(2, "a"), "#3");
  EXPECT_EQ(table.line(2), 7);
}

TEST(Csv, ColumnsInAnyOrderAndExtraColumnsIgnored) {
  const CsvTable table = ParseCsv("extra, lon ,lat\nfoo,13.5,55.7\n", "t.csv");
  EXPECT_DOUBLE_EQ(table.GetDouble(0, "lat"), 55.7);
  EXPECT_DOUBLE_EQ(table.GetDouble(0, "lon"), 13.5);
  EXPECT_EQ(table.ColumnIndex("lat"), 2);
  EXPECT_FALSE(table.HasColumn("alt"));
  EXPECT_EQ(table.GetOptionalDouble(0, "alt"), std::nullopt);
}

TEST(Csv, LastLineWithoutNewlineAndTrimmedValues) {
  const CsvTable table = ParseCsv("a,b\n 1 ,\t+2.5e1", "t.csv");
  ASSERT_EQ(table.num_rows(), 1u);
  EXPECT_EQ(table.GetInt64(0, "a"), 1);
  EXPECT_DOUBLE_EQ(table.GetDouble(0, "b"), 25.0);
}

TEST(Csv, EmptyFileIsRefused) {
  EXPECT_INPUT_ERROR(ParseCsv("", "e.csv"), "e.csv", 0, "", "empty file, expected a header");
  EXPECT_INPUT_ERROR(ParseCsv("\n\n# only a comment\n", "e.csv"), "e.csv", 0, "", "empty file");
}

TEST(Csv, HeaderOnlyIsValidWithZeroRows) {
  const CsvTable table = ParseCsv("a,b,c\r\n", "h.csv");
  EXPECT_EQ(table.num_rows(), 0u);
  EXPECT_EQ(table.num_columns(), 3u);
}

// Batches hold the rows in file order with their own line numbers and the
// header each time; a header-only file gives one empty batch; an error in a
// later batch names its line of the file.
TEST(Csv, BatchesKeepTheHeaderAndTheLines) {
  const std::string text = "# note\na,b\n1,2\n\n3,4\n5,6\n";
  std::vector<std::vector<int64_t>> lines;
  std::vector<std::string> values;
  ParseCsvInBatches(text, "b.csv", 2, [&](CsvTable& batch) {
    EXPECT_EQ(batch.name(), "b.csv");
    EXPECT_EQ(batch.header_line(), 2);
    ASSERT_EQ(batch.num_columns(), 2u);
    lines.emplace_back();
    for (size_t row = 0; row < batch.num_rows(); ++row) {
      lines.back().push_back(batch.line(row));
      values.push_back(batch.GetString(row, "b"));
    }
    CsvTable taken = std::move(batch);  // the callback may move: the next batch is whole
    EXPECT_EQ(taken.header().size(), 2u);
  });
  EXPECT_EQ(lines, (std::vector<std::vector<int64_t>>{{3, 5}, {6}}));
  EXPECT_EQ(values, (std::vector<std::string>{"2", "4", "6"}));

  int batches = 0;
  ParseCsvInBatches("a,b\n", "h.csv", 2, [&](CsvTable& batch) {
    ++batches;
    EXPECT_EQ(batch.num_rows(), 0u);
  });
  EXPECT_EQ(batches, 1);
  int exact = 0;
  ParseCsvInBatches("a\n1\n2\n", "e.csv", 2, [&](CsvTable&) { ++exact; });
  EXPECT_EQ(exact, 1);  // two rows in a batch of two: no empty batch after it
  EXPECT_INPUT_ERROR(ParseCsvInBatches("a,b\n1,2\n3,4\n5\n", "w.csv", 2, [](CsvTable&) {}), "w.csv",
                     4, "", "row has 1 fields, header has 2");
}

TEST(Csv, WrongFieldCountNamesTheLine) {
  EXPECT_INPUT_ERROR(ParseCsv("a,b,c,d,e\n1,2,3,4,5\n1,2,3\n", "w.csv"), "w.csv", 3, "",
                     "row has 3 fields, header has 5");
}

TEST(Csv, DuplicateHeaderNamesAreRefused) {
  EXPECT_INPUT_ERROR(ParseCsv("lat,lon,lat\n", "d.csv"), "d.csv", 1, "lat",
                     "duplicate column 'lat' (columns 1 and 3)");
}

TEST(Csv, MissingColumnListsTheHeader) {
  const CsvTable table = ParseCsv("# note\na,b,c\n1,2,3\n", "m.csv");
  EXPECT_INPUT_ERROR(table.RequireColumns({"a", "lat"}), "m.csv", 2, "lat",
                     "missing column 'lat' (header has: a, b, c)");
  EXPECT_INPUT_ERROR(table.GetDouble(0, "lat"), "m.csv", 2, "lat", "missing column 'lat'");
}

TEST(Csv, BadNumbersNameFileLineAndColumn) {
  const CsvTable table =
      ParseCsv("id,x\nr1,abc\nr2,nan\nr3,-inf\nr4,\nr5,1.5\nr6,1e999\n", "n.csv");
  EXPECT_INPUT_ERROR(table.GetDouble(0, "x"), "n.csv", 2, "x", "not a number: 'abc'");
  EXPECT_INPUT_ERROR(table.GetDouble(1, "x"), "n.csv", 3, "x", "not a finite number: 'nan'");
  EXPECT_INPUT_ERROR(table.GetDouble(2, "x"), "n.csv", 4, "x", "not a finite number: '-inf'");
  EXPECT_INPUT_ERROR(table.GetDouble(3, "x"), "n.csv", 5, "x", "empty value");
  EXPECT_INPUT_ERROR(table.GetInt64(4, "x"), "n.csv", 6, "x", "not an integer: '1.5'");
  EXPECT_INPUT_ERROR(table.GetDouble(5, "x"), "n.csv", 7, "x", "not a number: '1e999'");
  EXPECT_INPUT_ERROR(table.GetOptionalDouble(0, "x"), "n.csv", 2, "x", "not a number");
  EXPECT_EQ(table.GetOptionalDouble(3, "x"), std::nullopt);
}

TEST(Csv, NonFiniteOnRequest) {
  const CsvTable table = ParseCsv("x\nnan\ninf\n", "n.csv");
  EXPECT_TRUE(std::isnan(table.GetDouble(0, "x", {}, NonFinite::kAllow)));
  EXPECT_TRUE(std::isinf(table.GetDouble(1, "x", {}, NonFinite::kAllow)));
}

TEST(Csv, RangesAndIntegerMinimum) {
  const CsvTable table = ParseCsv("a,n\n360,-1\n0,3\n", "r.csv");
  EXPECT_INPUT_ERROR(table.GetDouble(0, "a", ValueRange::HalfOpen(0, 360)), "r.csv", 2, "a",
                     "value '360' outside [0, 360)");
  EXPECT_INPUT_ERROR(table.GetDouble(1, "a", ValueRange::LeftOpen(0, 360)), "r.csv", 3, "a",
                     "value '0' outside (0, 360]");
  EXPECT_INPUT_ERROR(table.GetInt64(0, "n", 0), "r.csv", 2, "n", "below 0");
  EXPECT_EQ(table.GetInt64(1, "n", 0), 3);
}

TEST(Csv, MalformedQuotesAreRefused) {
  EXPECT_INPUT_ERROR(ParseCsv("a,b\n1,\"open\n2,3\n", "q.csv"), "q.csv", 2, "b",
                     "quoted field is not closed");
  EXPECT_INPUT_ERROR(ParseCsv("a,b\n\"x\"y,2\n", "q.csv"), "q.csv", 2, "a",
                     "after a closing quote");
  EXPECT_INPUT_ERROR(ParseCsv("a,b\n1,x\"y\n", "q.csv"), "q.csv", 2, "b",
                     "quote inside an unquoted field");
}

TEST(Csv, ReadsFilesAndReportsUnreadableOnes) {
  testing::TempDir dir;
  const std::string path = dir.File("t.csv");
  testing::WriteTextFile(path, "a\n1\n");
  const CsvTable table = ReadCsvFile(path);
  EXPECT_EQ(table.name(), path);
  EXPECT_EQ(table.GetInt64(0, "a"), 1);
  EXPECT_THROW(ReadCsvFile(dir.File("absent.csv")), IoError);
}

TEST(Csv, NumberTextParsing) {
  EXPECT_EQ(ParseDouble("+1.5"), 1.5);
  EXPECT_EQ(ParseDouble("-.5"), -0.5);
  EXPECT_EQ(ParseDouble("+-1"), std::nullopt);
  EXPECT_EQ(ParseDouble("1,5"), std::nullopt);
  EXPECT_EQ(ParseDouble("0x10"), std::nullopt);
  EXPECT_EQ(ParseInt64("007"), 7);
  EXPECT_EQ(ParseInt64("-3"), -3);
  EXPECT_EQ(ParseInt64("3.0"), std::nullopt);
  EXPECT_EQ(ParseInt64(""), std::nullopt);
}

}  // namespace
}  // namespace bimodal
