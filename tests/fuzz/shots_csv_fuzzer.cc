// Fuzz target (issue 12): the shots table, ParseCsv then ParseShots.
// Contract: tests/fuzz/fuzz_support.h.
#include <cstddef>
#include <cstdint>

#include "shared/tables/csv.h"
#include "shared/tables/shots.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bimodal;  // NOLINT(google-build-using-namespace)
  fuzz::AcceptOrRefuse(
      [&] { ParseShots(ParseCsv(fuzz::AsText(data, size), "shots.csv"), "/shots"); });
  return 0;
}
