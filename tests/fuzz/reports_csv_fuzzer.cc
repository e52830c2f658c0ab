// Fuzz target (issue 12): the measurement reports, ParseCsv then ParseReports, with
// each policy for a cell heard twice in one report.
// Contract: tests/fuzz/fuzz_support.h.
#include <cstddef>
#include <cstdint>
#include <optional>

#include "shared/tables/csv.h"
#include "shared/tables/reports.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bimodal;  // NOLINT(google-build-using-namespace)
  std::optional<CsvTable> table;
  if (!fuzz::AcceptOrRefuse([&] { table = ParseCsv(fuzz::AsText(data, size), "reports.csv"); })) {
    return 0;
  }
  for (DuplicateCells policy :
       {DuplicateCells::kReject, DuplicateCells::kKeepFirst, DuplicateCells::kKeepStrongest}) {
    ReportsOptions options;
    options.duplicate_cells = policy;
    fuzz::AcceptOrRefuse([&] { ParseReports(*table, options); });
  }
  return 0;
}
