// Fuzz target (issue 12): the evaluation's truth and occlusion tables
// (tools/evaluate, crossval), ParseCsv then ParseTruth and ParseOcclusion on
// the same bytes. Contract: tests/fuzz/fuzz_support.h.
#include <cstddef>
#include <cstdint>

#include "shared/tables/csv.h"
#include "shared/tables/truth.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bimodal;  // NOLINT(google-build-using-namespace)
  fuzz::AcceptOrRefuse([&] { ParseTruth(ParseCsv(fuzz::AsText(data, size), "truth.csv")); });
  fuzz::AcceptOrRefuse(
      [&] { ParseOcclusion(ParseCsv(fuzz::AsText(data, size), "occlusion.csv")); });
  return 0;
}
