// Measurement reports (NMR; FORMATS.md, "Measurement reports"): a CSV in long
// format, one row per cell heard, grouped into one Report per report_id.
//
// Columns: `report_id`, `cell_id` (text, trimmed), `rss_dbm` (finite, within
// kRssRangeDbm: a value outside is a unit or sign mistake, not a weak signal).
// Optional: `time_s` (any epoch), `track_id`, `timing_advance` (integer >= 0).
// Rows of one report need not be adjacent, but must agree on time_s and
// track_id, and may name a cell only once (see ReportsOptions). Reports with one cell are valid:
// whether that is enough to localize is the estimator's call, not the reader's.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "shared/tables/csv.h"

namespace bimodal {

// Plausible received power: thermal noise in 200 kHz is about -121 dBm and
// GSM RxLev ends at -110; LTE RSRP goes to -140. Nothing is received above 0.
inline const ValueRange kRssRangeDbm = ValueRange::Closed(-150.0, 0.0);

struct CellMeasurement {
  std::string cell_id;
  double rss_dbm = 0.0;
  std::optional<int64_t> timing_advance;
  int64_t line = 0;  // of the row in the CSV; 0 when not from a CSV
};

struct Report {
  std::string report_id;
  std::optional<std::string> track_id;
  std::optional<double> time_s;
  std::vector<CellMeasurement> cells;  // in file order
  int64_t line = 0;                    // of the report's first row
};

// What to do with a cell listed twice in one report.
enum class DuplicateCells {
  kReject,         // InputError naming both lines
  kKeepFirst,      // keep the first row (in NMR logs the serving cell comes first)
  kKeepStrongest,  // keep the row with the higher rss_dbm
};

struct ReportsOptions {
  // Refused by default, since a repeated cell usually means rows of two
  // reports share an id. Real logs do repeat cells, though: the Jiading NMR
  // lists the serving cell again as a neighbour, mostly at another level, in
  // 141 of its 11015 reports; readers of such logs choose kKeepFirst.
  DuplicateCells duplicate_cells = DuplicateCells::kReject;
};

struct ReportsStats {
  int64_t duplicate_cells_dropped = 0;  // rows dropped under kKeepFirst/kKeepStrongest
};

// Reports in order of first appearance. Throws InputError; IoError if unreadable.
// `stats`, when given, receives what was dropped. The file is parsed in
// batches of rows (ReadCsvFileInBatches): its text and the reports are held,
// never a table of all its cells. Since rows of one report need not be
// adjacent, no report is known complete before the file's end; to hand
// reports on as they complete, ReportFileStream reads the file twice.
std::vector<Report> ReadReportsFile(const std::string& path, const ReportsOptions& options = {},
                                    ReportsStats* stats = nullptr);
std::vector<Report> ParseReports(const CsvTable& table, const ReportsOptions& options = {},
                                 ReportsStats* stats = nullptr);

// A report file read twice, so that its reports can be handed on before its
// end: first every row's values are checked and each report's rows counted
// (the constructor), then ForEach reads it again and hands on each report,
// in order of first appearance, as soon as its last row is read and every
// report before it has been handed on. What is held is the row counts
// (about 60 bytes per report, freed as reports begin) and the reports begun
// and not handed on: one at a time when the rows of each report are
// adjacent, as loggers write them. The same reports as ReadReportsFile.
// Errors: the constructor throws what ReadReportsFile throws for a bad value
// or a missing column; ForEach throws, after the reports before it were
// handed on, for rows of one report that disagree on time_s or track_id or
// repeat a cell, and IoError if the file changed between the two reads.
class ReportFileStream {
 public:
  explicit ReportFileStream(std::string path, ReportsOptions options = {});
  size_t num_reports() const { return num_reports_; }
  // Once only (the row counts are used up).
  void ForEach(const std::function<void(const Report&)>& on_report, ReportsStats* stats = nullptr);

 private:
  std::string path_;
  ReportsOptions options_;
  std::unordered_map<std::string, size_t> rows_of_;
  size_t num_reports_ = 0;
  bool used_ = false;
};

}  // namespace bimodal
