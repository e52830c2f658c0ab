// Fuzz target (issue 12): the cells table, ParseCsv then ParseCells.
// Contract: tests/fuzz/fuzz_support.h.
#include <cstddef>
#include <cstdint>

#include "shared/tables/cells.h"
#include "shared/tables/csv.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bimodal;  // NOLINT(google-build-using-namespace)
  fuzz::AcceptOrRefuse([&] { ParseCells(ParseCsv(fuzz::AsText(data, size), "cells.csv")); });
  return 0;
}
