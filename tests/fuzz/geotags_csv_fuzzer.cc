// Fuzz target (issue 12): the geotags table, ParseCsv then ParseGeotags.
// Contract: tests/fuzz/fuzz_support.h.
#include <cstddef>
#include <cstdint>

#include "shared/tables/csv.h"
#include "shared/tables/geotags.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bimodal;  // NOLINT(google-build-using-namespace)
  fuzz::AcceptOrRefuse([&] { ParseGeotags(ParseCsv(fuzz::AsText(data, size), "geotags.csv")); });
  return 0;
}
