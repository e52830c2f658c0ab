#include "shared/tables/csv.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "shared/util/error.h"
#include "shared/util/file.h"
#include "shared/util/numbers.h"

namespace bimodal {
namespace {

bool IsBlank(char c) { return c == ' ' || c == '\t'; }

std::string_view Trim(std::string_view text) {
  while (!text.empty() && IsBlank(text.front())) text.remove_prefix(1);
  while (!text.empty() && IsBlank(text.back())) text.remove_suffix(1);
  return text;
}

// from_chars refuses a leading '+', which spreadsheets write; "+-1" stays refused.
std::string FormatBound(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%g", value);
  return buffer;
}

// Splits CSV text into records, one at a time, counting physical lines so that
// every record (and every error) carries the line where it starts.
class CsvReader {
 public:
  CsvReader(std::string_view text, const std::string& name) : text_(text), name_(name) {
    constexpr std::string_view kBom = "\xEF\xBB\xBF";
    if (text_.substr(0, kBom.size()) == kBom) pos_ = kBom.size();
  }

  // Skips blank lines (and, when `skip_comments`, '#' lines); false at the end.
  bool SkipToRecord(bool skip_comments) {
    while (pos_ < text_.size()) {
      size_t end = text_.find('\n', pos_);
      if (end == std::string_view::npos) end = text_.size();
      const std::string_view line = Trim(StripCr(text_.substr(pos_, end - pos_)));
      const bool comment = skip_comments && !line.empty() && line.front() == '#';
      if (!line.empty() && !comment) return true;
      pos_ = end + 1;
      ++line_;
    }
    return false;
  }

  int64_t line() const { return line_; }

  // Reads one record starting at the current position into `fields`.
  // `header` (may be empty) names the fields in errors.
  void ReadRecord(std::vector<std::string>* fields, const std::vector<std::string>& header) {
    fields->clear();
    while (true) {
      std::string field;
      const bool quoted = pos_ < text_.size() && text_[pos_] == '"';
      if (quoted) {
        ReadQuoted(&field, FieldName(header, fields->size()));
      } else {
        ReadUnquoted(&field, FieldName(header, fields->size()));
      }
      fields->push_back(std::move(field));
      if (pos_ >= text_.size()) return;
      const char c = text_[pos_++];
      if (c == ',') continue;
      ++line_;  // c is '\n' (a preceding '\r' was consumed by the field readers)
      return;
    }
  }

 private:
  static std::string_view StripCr(std::string_view line) {
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    return line;
  }

  static std::string FieldName(const std::vector<std::string>& header, size_t index) {
    if (index < header.size() && !header[index].empty()) return header[index];
    return "column " + std::to_string(index + 1);
  }

  // Leaves pos_ on the ',' or '\n' that ends the field, or at the end.
  void ReadUnquoted(std::string* field, const std::string& field_name) {
    const size_t start = pos_;
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == ',' || c == '\n') break;
      if (c == '"') {
        throw InputError(name_, line_, field_name,
                         "quote inside an unquoted field (quote the whole field and double "
                         "the inner quotes)");
      }
      ++pos_;
    }
    std::string_view value = text_.substr(start, pos_ - start);
    if (!value.empty() && value.back() == '\r' && (pos_ == text_.size() || text_[pos_] == '\n')) {
      value.remove_suffix(1);
    }
    field->assign(value);
  }

  void ReadQuoted(std::string* field, const std::string& field_name) {
    const int64_t open_line = line_;
    ++pos_;  // the opening quote
    while (true) {
      if (pos_ >= text_.size()) {
        throw InputError(name_, open_line, field_name, "quoted field is not closed");
      }
      const char c = text_[pos_++];
      if (c == '"') {
        if (pos_ < text_.size() && text_[pos_] == '"') {
          field->push_back('"');
          ++pos_;
          continue;
        }
        break;
      }
      if (c == '\n') ++line_;
      field->push_back(c);
    }
    if (pos_ < text_.size() && text_[pos_] == '\r' &&
        (pos_ + 1 == text_.size() || text_[pos_ + 1] == '\n')) {
      ++pos_;
    }
    if (pos_ < text_.size() && text_[pos_] != ',' && text_[pos_] != '\n') {
      throw InputError(
          name_, line_, field_name,
          std::string("unexpected character '") + text_[pos_] + "' after a closing quote");
    }
  }

  std::string_view text_;
  const std::string& name_;
  size_t pos_ = 0;
  int64_t line_ = 1;
};

void CheckHeader(const std::vector<std::string>& header, const std::string& name, int64_t line) {
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i].empty()) continue;  // unnamed (e.g. a pandas index): never addressed
    for (size_t j = 0; j < i; ++j) {
      if (header[j] == header[i]) {
        throw InputError(name, line, header[i],
                         "duplicate column '" + header[i] + "' (columns " + std::to_string(j + 1) +
                             " and " + std::to_string(i + 1) + ")");
      }
    }
  }
}

}  // namespace

bool ValueRange::Contains(double value) const {
  const bool above_lo = lo_open ? value > lo : value >= lo;
  const bool below_hi = hi_open ? value < hi : value <= hi;
  return above_lo && below_hi;
}

std::string ValueRange::ToString() const {
  return std::string(lo_open ? "(" : "[") + FormatBound(lo) + ", " + FormatBound(hi) +
         (hi_open ? ")" : "]");
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string joined;
  for (const std::string& name : names) {
    if (!joined.empty()) joined += ", ";
    joined += name;
  }
  return joined;
}

void ParseCsvInBatches(std::string_view text, const std::string& name, size_t batch_rows,
                       const std::function<void(CsvTable&)>& on_batch) {
  if (batch_rows == 0) throw std::invalid_argument("ParseCsvInBatches: batch_rows must be >= 1");
  CsvTable table;
  table.name_ = name;
  CsvReader reader(text, name);
  if (!reader.SkipToRecord(/*skip_comments=*/true)) {
    throw InputError(name, 0, "", "empty file, expected a header");
  }
  table.header_line_ = reader.line();
  reader.ReadRecord(&table.header_, {});
  for (std::string& column : table.header_) column = std::string(Trim(column));
  CheckHeader(table.header_, name, table.header_line_);
  const std::vector<std::string> header = table.header_;
  const int64_t header_line = table.header_line_;

  const size_t num_columns = header.size();
  std::vector<std::string> fields;
  bool delivered = false;  // a header-only file still gives one (empty) batch
  while (reader.SkipToRecord(/*skip_comments=*/false)) {
    const int64_t line = reader.line();
    reader.ReadRecord(&fields, header);
    if (fields.size() != num_columns) {
      throw InputError(name, line, "",
                       "row has " + std::to_string(fields.size()) + " fields, header has " +
                           std::to_string(num_columns));
    }
    table.lines_.push_back(line);
    for (std::string& field : fields) table.cells_.push_back(std::move(field));
    if (table.num_rows() == batch_rows) {
      on_batch(table);
      delivered = true;
      // Whatever the callback moved, the next batch starts afresh.
      table.name_ = name;
      table.header_ = header;
      table.header_line_ = header_line;
      table.lines_.clear();
      table.cells_.clear();
    }
  }
  if (!delivered || table.num_rows() > 0) on_batch(table);
}

CsvTable ParseCsv(std::string_view text, const std::string& name) {
  CsvTable whole;
  ParseCsvInBatches(text, name, std::numeric_limits<size_t>::max(),
                    [&](CsvTable& table) { whole = std::move(table); });
  return whole;
}

CsvTable ReadCsvFile(const std::string& path) { return ParseCsv(ReadFileToString(path), path); }

void ReadCsvFileInBatches(const std::string& path, size_t batch_rows,
                          const std::function<void(CsvTable&)>& on_batch) {
  ParseCsvInBatches(ReadFileToString(path), path, batch_rows, on_batch);
}

int CsvTable::ColumnIndex(std::string_view column) const {
  for (size_t i = 0; i < header_.size(); ++i) {
    if (header_[i] == column) return static_cast<int>(i);
  }
  return -1;
}

std::string CsvTable::MissingColumnMessage(std::string_view column) const {
  return "missing column '" + std::string(column) + "' (header has: " + JoinNames(header_) + ")";
}

void CsvTable::RequireColumns(std::initializer_list<std::string_view> columns) const {
  for (const std::string_view column : columns) {
    if (!HasColumn(column)) FailHeader(column, MissingColumnMessage(column));
  }
}

void CsvTable::Fail(size_t row, std::string_view column, const std::string& message) const {
  throw InputError(name_, lines_[row], std::string(column), message);
}

void CsvTable::FailHeader(std::string_view column, const std::string& message) const {
  throw InputError(name_, header_line_, std::string(column), message);
}

std::string_view CsvTable::Text(size_t row, std::string_view column) const {
  const int index = ColumnIndex(column);
  if (index < 0) return {};
  return Trim(cells_[row * header_.size() + static_cast<size_t>(index)]);
}

std::string_view CsvTable::Required(size_t row, std::string_view column) const {
  if (!HasColumn(column)) FailHeader(column, MissingColumnMessage(column));
  const std::string_view text = Text(row, column);
  if (text.empty()) Fail(row, column, "empty value");
  return text;
}

std::string CsvTable::GetString(size_t row, std::string_view column) const {
  return std::string(Required(row, column));
}

std::optional<std::string> CsvTable::GetOptionalString(size_t row, std::string_view column) const {
  const std::string_view text = Text(row, column);
  if (text.empty()) return std::nullopt;
  return std::string(text);
}

double CsvTable::GetDouble(size_t row, std::string_view column, const ValueRange& range,
                           NonFinite non_finite) const {
  const std::string_view text = Required(row, column);
  const std::optional<double> value = ParseDouble(text);
  if (!value) Fail(row, column, "not a number: '" + std::string(text) + "'");
  if (!std::isfinite(*value)) {
    if (non_finite == NonFinite::kReject) {
      Fail(row, column, "not a finite number: '" + std::string(text) + "'");
    }
    return *value;  // NaN has no place in a range; infinities are taken as given
  }
  if (!range.Contains(*value)) {
    Fail(row, column, "value '" + std::string(text) + "' outside " + range.ToString());
  }
  return *value;
}

std::optional<double> CsvTable::GetOptionalDouble(size_t row, std::string_view column,
                                                  const ValueRange& range,
                                                  NonFinite non_finite) const {
  if (Text(row, column).empty()) return std::nullopt;
  return GetDouble(row, column, range, non_finite);
}

int64_t CsvTable::GetInt64(size_t row, std::string_view column, int64_t min) const {
  const std::string_view text = Required(row, column);
  const std::optional<int64_t> value = ParseInt64(text);
  if (!value) Fail(row, column, "not an integer: '" + std::string(text) + "'");
  if (*value < min) {
    Fail(row, column, "value '" + std::string(text) + "' below " + std::to_string(min));
  }
  return *value;
}

std::optional<int64_t> CsvTable::GetOptionalInt64(size_t row, std::string_view column,
                                                  int64_t min) const {
  if (Text(row, column).empty()) return std::nullopt;
  return GetInt64(row, column, min);
}

}  // namespace bimodal
