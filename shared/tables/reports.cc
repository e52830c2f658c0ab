#include "shared/tables/reports.h"

#include <cstdio>
#include <deque>
#include <stdexcept>
#include <unordered_map>
#include <utility>

#include "shared/util/error.h"

namespace bimodal {
namespace {

std::string Describe(const std::optional<std::string>& value) {
  return value ? "'" + *value + "'" : "none";
}

std::string Describe(const std::optional<double>& value) {
  if (!value) return "none";
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.15g", *value);  // epoch seconds keep their ms
  return buffer;
}

// Refuses a row whose `column` disagrees with its report's first row.
template <typename T>
void CheckAgrees(const CsvTable& table, size_t row, const char* column, const Report& report,
                 const std::optional<T>& value, const std::optional<T>& first) {
  if (value == first) return;
  table.Fail(row, column,
             "report '" + report.report_id + "' has " + column + " " + Describe(first) +
                 " on line " + std::to_string(report.line) + " but " + Describe(value) + " here");
}

void AddMeasurement(const CsvTable& table, size_t row, CellMeasurement measurement,
                    const ReportsOptions& options, ReportsStats* stats, Report* report) {
  for (CellMeasurement& other : report->cells) {
    if (other.cell_id != measurement.cell_id) continue;
    switch (options.duplicate_cells) {
      case DuplicateCells::kReject:
        table.Fail(row, "cell_id",
                   "cell '" + measurement.cell_id + "' appears twice in report '" +
                       report->report_id + "' (first on line " + std::to_string(other.line) + ")");
      case DuplicateCells::kKeepFirst:
        break;
      case DuplicateCells::kKeepStrongest:
        if (measurement.rss_dbm > other.rss_dbm) other = std::move(measurement);
        break;
    }
    ++stats->duplicate_cells_dropped;
    return;
  }
  report->cells.push_back(std::move(measurement));
}

// One row's values, checked.
struct ReportRow {
  std::string report_id;
  std::optional<std::string> track_id;
  std::optional<double> time_s;
  CellMeasurement measurement;
};

ReportRow ParseRow(const CsvTable& table, size_t row) {
  ReportRow parsed;
  parsed.report_id = table.GetString(row, "report_id");
  parsed.track_id = table.GetOptionalString(row, "track_id");
  parsed.time_s = table.GetOptionalDouble(row, "time_s");
  parsed.measurement.line = table.line(row);
  parsed.measurement.cell_id = table.GetString(row, "cell_id");
  parsed.measurement.rss_dbm = table.GetDouble(row, "rss_dbm", kRssRangeDbm);
  parsed.measurement.timing_advance = table.GetOptionalInt64(row, "timing_advance", 0);
  return parsed;
}

void RequireReportColumns(const CsvTable& table) {
  table.RequireColumns({"report_id", "cell_id", "rss_dbm"});
}

// Reports from tables of rows (a file's batches, in order), in order of
// first appearance. Given each report's row count (`rows_left`), a report
// is complete at its last row, and complete reports at the front are handed
// to `on_report` and dropped; otherwise all are held until Finish.
class ReportsBuilder {
 public:
  ReportsBuilder(const ReportsOptions& options, ReportsStats* stats,
                 std::unordered_map<std::string, size_t>* rows_left = nullptr,
                 std::function<void(Report&)> on_report = nullptr)
      : options_(options),
        stats_(stats != nullptr ? stats : &ignored_),
        rows_left_(rows_left),
        on_report_(std::move(on_report)) {
    *stats_ = ReportsStats();
  }

  void Add(const CsvTable& table) {
    RequireReportColumns(table);
    for (size_t row = 0; row < table.num_rows(); ++row) {
      ReportRow parsed = ParseRow(table, row);
      const auto [it, inserted] = slot_of_.emplace(parsed.report_id, Slot{});
      Slot& slot = it->second;
      if (inserted) {
        slot.index = first_held_ + held_.size();
        if (rows_left_ != nullptr) slot.rows_left = TakeRowCount(table, row, parsed.report_id);
        Report report;
        report.report_id = std::move(parsed.report_id);
        report.track_id = std::move(parsed.track_id);
        report.time_s = parsed.time_s;
        report.line = parsed.measurement.line;
        held_.push_back({std::move(report), false});
      } else {
        const Report& report = held_[slot.index - first_held_].report;
        CheckAgrees(table, row, "track_id", report, parsed.track_id, report.track_id);
        CheckAgrees(table, row, "time_s", report, parsed.time_s, report.time_s);
      }
      const size_t index = slot.index - first_held_;
      AddMeasurement(table, row, std::move(parsed.measurement), options_, stats_,
                     &held_[index].report);
      if (rows_left_ != nullptr && --slot.rows_left == 0) {
        held_[index].complete = true;
        slot_of_.erase(it);
        HandOnCompleted();
      }
    }
  }

  // The reports still held; with row counts, none, or the file changed
  // between its two reads (IoError naming `path`).
  std::vector<Report> Finish(const std::string& path) && {
    if (rows_left_ != nullptr && (!held_.empty() || !rows_left_->empty())) {
      throw IoError(path, "the file changed between its two reads");
    }
    std::vector<Report> reports;
    reports.reserve(held_.size());
    for (Held& held : held_) {
      held.report.cells.shrink_to_fit();
      reports.push_back(std::move(held.report));
    }
    return reports;
  }

 private:
  struct Slot {
    size_t index = 0;      // of the report since the first, in order of first appearance
    size_t rows_left = 0;  // with row counts: rows not yet read
  };
  struct Held {
    Report report;
    bool complete = false;  // all its rows read
  };

  size_t TakeRowCount(const CsvTable& table, size_t row, const std::string& report_id) {
    const auto count = rows_left_->find(report_id);
    if (count == rows_left_->end()) {
      throw IoError(table.name(), "the file changed between its two reads (report '" + report_id +
                                      "' on line " + std::to_string(table.line(row)) + " is new)");
    }
    const size_t rows = count->second;
    rows_left_->erase(count);
    return rows;
  }

  void HandOnCompleted() {
    while (!held_.empty() && held_.front().complete) {
      held_.front().report.cells.shrink_to_fit();
      on_report_(held_.front().report);
      held_.pop_front();
      ++first_held_;
    }
  }

  const ReportsOptions& options_;
  ReportsStats ignored_;
  ReportsStats* stats_;
  std::unordered_map<std::string, size_t>* rows_left_;
  std::function<void(Report&)> on_report_;
  std::deque<Held> held_;  // from the first not handed on, in order of first appearance
  size_t first_held_ = 0;  // index of held_.front()
  std::unordered_map<std::string, Slot> slot_of_;  // of the reports begun and not complete
};

// Rows parsed per batch when reading a file: a million-row file's cells are
// never all held at once.
constexpr size_t kReportRowsPerBatch = 65536;

}  // namespace

std::vector<Report> ParseReports(const CsvTable& table, const ReportsOptions& options,
                                 ReportsStats* stats) {
  ReportsBuilder builder(options, stats);
  builder.Add(table);
  return std::move(builder).Finish(table.name());
}

std::vector<Report> ReadReportsFile(const std::string& path, const ReportsOptions& options,
                                    ReportsStats* stats) {
  ReportsBuilder builder(options, stats);
  ReadCsvFileInBatches(path, kReportRowsPerBatch, [&](CsvTable& batch) { builder.Add(batch); });
  return std::move(builder).Finish(path);
}

ReportFileStream::ReportFileStream(std::string path, ReportsOptions options)
    : path_(std::move(path)), options_(options) {
  ReadCsvFileInBatches(path_, kReportRowsPerBatch, [&](CsvTable& batch) {
    RequireReportColumns(batch);
    for (size_t row = 0; row < batch.num_rows(); ++row) {
      ++rows_of_[ParseRow(batch, row).report_id];
    }
  });
  num_reports_ = rows_of_.size();
}

void ReportFileStream::ForEach(const std::function<void(const Report&)>& on_report,
                               ReportsStats* stats) {
  if (used_) throw std::logic_error("ReportFileStream::ForEach called twice");
  used_ = true;
  ReportsBuilder builder(options_, stats, &rows_of_, [&](Report& report) { on_report(report); });
  ReadCsvFileInBatches(path_, kReportRowsPerBatch, [&](CsvTable& batch) { builder.Add(batch); });
  std::move(builder).Finish(path_);
}

}  // namespace bimodal
