// The project's one CSV reader (RFC 4180) and typed, named access to its cells.
//
// Dialect, chosen to accept what spreadsheets and pandas write and to refuse
// what is ambiguous:
// - fields separated by ',', records ended by LF or CRLF; a UTF-8 BOM is skipped;
// - a field may be quoted ("..."), with "" for a quote; a quoted field may hold
//   commas and line breaks; a quote inside an unquoted field is an error;
// - lines that are empty or hold only spaces and tabs are skipped anywhere;
// - lines starting with '#' are comments only before the header (a provenance
//   note on top of a file); after it, '#' is data, since ids may start with it;
// - a header is required; columns are addressed by name, in any order, and
//   columns no reader asks for are ignored; duplicate names are an error;
// - every data row must have as many fields as the header;
// - the typed accessors trim spaces and tabs around a value; an empty value is
//   "absent" for the optional accessors and an error for the required ones.
// Every refusal is an InputError(file, line, column, message), line 1-based.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace bimodal {

// An interval for range checks, closed unless a bound is marked open; errors
// print it in interval notation, e.g. "[0, 360)".
struct ValueRange {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;

  static ValueRange Closed(double lo, double hi) { return {lo, hi, false, false}; }
  static ValueRange AtLeast(double lo) { return {lo, std::numeric_limits<double>::infinity()}; }
  static ValueRange Positive() { return {0.0, std::numeric_limits<double>::infinity(), true}; }
  // [lo, hi), e.g. an azimuth in [0, 360).
  static ValueRange HalfOpen(double lo, double hi) { return {lo, hi, false, true}; }
  // (lo, hi], e.g. a beamwidth in (0, 360].
  static ValueRange LeftOpen(double lo, double hi) { return {lo, hi, true, false}; }

  bool Contains(double value) const;
  std::string ToString() const;
};

// Whether a double accessor accepts NaN and infinities (spelled nan, inf, infinity).
enum class NonFinite { kReject, kAllow };

class CsvTable {
 public:
  // The file name (or the name given to ParseCsv), used in every error.
  const std::string& name() const { return name_; }
  const std::vector<std::string>& header() const { return header_; }
  int64_t header_line() const { return header_line_; }
  size_t num_rows() const { return lines_.size(); }
  size_t num_columns() const { return header_.size(); }
  // 1-based line of the file where data row `row` (0-based) starts.
  int64_t line(size_t row) const { return lines_[row]; }

  bool HasColumn(std::string_view column) const { return ColumnIndex(column) >= 0; }
  // Index of the column named `column`, or -1.
  int ColumnIndex(std::string_view column) const;
  // Throws InputError(name, header_line, column, "missing column 'lat' (header
  // has: a, b)") for the first of `columns` that the header lacks. Readers call
  // it first, so a header-only file with a missing column is refused too.
  void RequireColumns(std::initializer_list<std::string_view> columns) const;

  // The value, trimmed; empty when the column is absent.
  std::string_view Text(size_t row, std::string_view column) const;

  // Required accessors: the column must exist and the value be non-empty.
  std::string GetString(size_t row, std::string_view column) const;
  double GetDouble(size_t row, std::string_view column, const ValueRange& range = {},
                   NonFinite non_finite = NonFinite::kReject) const;
  int64_t GetInt64(size_t row, std::string_view column,
                   int64_t min = std::numeric_limits<int64_t>::min()) const;

  // Optional accessors: nullopt when the column is absent or the value empty;
  // a value that is present must still be valid.
  std::optional<std::string> GetOptionalString(size_t row, std::string_view column) const;
  std::optional<double> GetOptionalDouble(size_t row, std::string_view column,
                                          const ValueRange& range = {},
                                          NonFinite non_finite = NonFinite::kReject) const;
  std::optional<int64_t> GetOptionalInt64(size_t row, std::string_view column,
                                          int64_t min = std::numeric_limits<int64_t>::min()) const;

  // Throws InputError(name, line(row), column, message): lets record readers
  // refuse a value with the same file/line/column as the accessors.
  [[noreturn]] void Fail(size_t row, std::string_view column, const std::string& message) const;
  // The same at the header line (for errors about the table as a whole).
  [[noreturn]] void FailHeader(std::string_view column, const std::string& message) const;

 private:
  friend void ParseCsvInBatches(std::string_view text, const std::string& name, size_t batch_rows,
                                const std::function<void(CsvTable&)>& on_batch);

  std::string_view Required(size_t row, std::string_view column) const;
  std::string MissingColumnMessage(std::string_view column) const;

  std::string name_;
  std::vector<std::string> header_;
  int64_t header_line_ = 0;
  std::vector<std::string> cells_;  // row-major, num_rows() x num_columns()
  std::vector<int64_t> lines_;
};

// Parses CSV text; `name` names the input in errors. Throws InputError.
CsvTable ParseCsv(std::string_view text, const std::string& name);
// Reads and parses a file; IoError when it cannot be read, InputError when refused.
CsvTable ReadCsvFile(const std::string& path);

// The same in batches of at most `batch_rows` rows (>= 1), in file order:
// each a table with the file's header and its rows' own line numbers, handed
// to `on_batch` (which may move from it) before the next is parsed, so that a
// large file's cells are never all held at once (its text is). A file with a
// header only gives one empty batch, so that readers check their columns.
void ParseCsvInBatches(std::string_view text, const std::string& name, size_t batch_rows,
                       const std::function<void(CsvTable&)>& on_batch);
void ReadCsvFileInBatches(const std::string& path, size_t batch_rows,
                          const std::function<void(CsvTable&)>& on_batch);

// "a, b, c": for messages that list what was expected.
std::string JoinNames(const std::vector<std::string>& names);

}  // namespace bimodal
