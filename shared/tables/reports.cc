#include "shared/tables/reports.h"

#include <cstdio>
#include <unordered_map>
#include <utility>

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

// Reports from tables of rows (a file's batches, in order).
class ReportsBuilder {
 public:
  ReportsBuilder(const ReportsOptions& options, ReportsStats* stats)
      : options_(options), stats_(stats != nullptr ? stats : &ignored_) {
    *stats_ = ReportsStats();
  }

  void Add(const CsvTable& table) {
    table.RequireColumns({"report_id", "cell_id", "rss_dbm"});
    for (size_t row = 0; row < table.num_rows(); ++row) {
      std::string report_id = table.GetString(row, "report_id");
      std::optional<std::string> track_id = table.GetOptionalString(row, "track_id");
      const std::optional<double> time_s = table.GetOptionalDouble(row, "time_s");
      CellMeasurement measurement;
      measurement.line = table.line(row);
      measurement.cell_id = table.GetString(row, "cell_id");
      measurement.rss_dbm = table.GetDouble(row, "rss_dbm", kRssRangeDbm);
      measurement.timing_advance = table.GetOptionalInt64(row, "timing_advance", 0);

      const auto [it, inserted] = index_of_.emplace(report_id, reports_.size());
      if (inserted) {
        Report report;
        report.report_id = std::move(report_id);
        report.track_id = std::move(track_id);
        report.time_s = time_s;
        report.line = measurement.line;
        reports_.push_back(std::move(report));
      } else {
        const Report& report = reports_[it->second];
        CheckAgrees(table, row, "track_id", report, track_id, report.track_id);
        CheckAgrees(table, row, "time_s", report, time_s, report.time_s);
      }
      AddMeasurement(table, row, std::move(measurement), options_, stats_, &reports_[it->second]);
    }
  }

  std::vector<Report> Finish() && {
    for (Report& report : reports_) report.cells.shrink_to_fit();
    return std::move(reports_);
  }

 private:
  const ReportsOptions& options_;
  ReportsStats ignored_;
  ReportsStats* stats_;
  std::vector<Report> reports_;
  std::unordered_map<std::string, size_t> index_of_;
};

// Rows parsed per batch when reading a file: a million-row file's cells are
// never all held at once, only its text and the reports.
constexpr size_t kReportRowsPerBatch = 65536;

}  // namespace

std::vector<Report> ParseReports(const CsvTable& table, const ReportsOptions& options,
                                 ReportsStats* stats) {
  ReportsBuilder builder(options, stats);
  builder.Add(table);
  return std::move(builder).Finish();
}

std::vector<Report> ReadReportsFile(const std::string& path, const ReportsOptions& options,
                                    ReportsStats* stats) {
  ReportsBuilder builder(options, stats);
  ReadCsvFileInBatches(path, kReportRowsPerBatch, [&](CsvTable& batch) { builder.Add(batch); });
  return std::move(builder).Finish();
}

}  // namespace bimodal
