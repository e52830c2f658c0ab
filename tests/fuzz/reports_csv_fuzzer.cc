// Fuzz target (issue 12): the measurement reports, ParseCsv then ParseReports, with
// each policy for a cell heard twice in one report; and ParseCsvInBatches
// (how report files are read) in batches of two rows, which must accept and
// refuse exactly what ParseCsv does and give the same rows and lines; and
// ReportFileStream on the input as a file, which must accept what
// ParseReports accepts and hand on the same reports in the same order (its
// error may be another one, since it checks every value before grouping).
// Contract: tests/fuzz/fuzz_support.h.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "shared/tables/csv.h"
#include "shared/tables/reports.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bimodal;  // NOLINT(google-build-using-namespace)
  const std::string_view text = fuzz::AsText(data, size);
  std::optional<CsvTable> table;
  const bool accepted = fuzz::AcceptOrRefuse([&] { table = ParseCsv(text, "reports.csv"); });
  std::vector<int64_t> batch_lines;
  std::vector<std::string> batch_first_fields;
  const bool batches_accepted = fuzz::AcceptOrRefuse([&] {
    ParseCsvInBatches(text, "reports.csv", 2, [&](CsvTable& batch) {
      if (batch.num_rows() > 2) fuzz::Fail("a batch of more than two rows");
      for (size_t row = 0; row < batch.num_rows(); ++row) {
        batch_lines.push_back(batch.line(row));
        batch_first_fields.emplace_back(batch.Text(row, batch.header().front()));
      }
    });
  });
  if (accepted != batches_accepted) fuzz::Fail("ParseCsvInBatches and ParseCsv disagree");
  if (!accepted) return 0;
  if (batch_lines.size() != table->num_rows()) fuzz::Fail("batches lost or added rows");
  for (size_t row = 0; row < table->num_rows(); ++row) {
    if (batch_lines[row] != table->line(row) ||
        batch_first_fields[row] != table->Text(row, table->header().front())) {
      fuzz::Fail("batches differ from the whole table at row " + std::to_string(row));
    }
  }
  const std::string path = fuzz::ScratchFile("reports.csv", text);
  for (DuplicateCells policy :
       {DuplicateCells::kReject, DuplicateCells::kKeepFirst, DuplicateCells::kKeepStrongest}) {
    ReportsOptions options;
    options.duplicate_cells = policy;
    std::vector<Report> reports;
    const bool parsed = fuzz::AcceptOrRefuse([&] { reports = ParseReports(*table, options); });
    size_t next = 0;
    const bool streamed = fuzz::AcceptOrRefuse([&] {
      ReportFileStream stream(path, options);
      if (parsed && stream.num_reports() != reports.size())
        fuzz::Fail("stream counts another number of reports");
      stream.ForEach([&](const Report& report) {
        if (!parsed) return;
        if (next >= reports.size() || report.report_id != reports[next].report_id ||
            report.cells.size() != reports[next].cells.size() ||
            report.line != reports[next].line) {
          fuzz::Fail("ReportFileStream hands on another report than ParseReports");
        }
        ++next;
      });
    });
    if (parsed != streamed) fuzz::Fail("ReportFileStream and ParseReports disagree");
    if (parsed && next != reports.size()) fuzz::Fail("ReportFileStream lost reports");
  }
  return 0;
}
