// Fuzz target (issue 12): the geolocation-API request (JSON on stdin), in both cell id
// forms.
// Contract: tests/fuzz/fuzz_support.h.
#include <cstddef>
#include <cstdint>

#include "shared/tables/geolocation_json.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bimodal;  // NOLINT(google-build-using-namespace)
  for (CellIdForm form : {CellIdForm::kShort, CellIdForm::kLong}) {
    fuzz::AcceptOrRefuse(
        [&] { ParseGeolocationRequest(fuzz::AsText(data, size), "request.json", form); });
  }
  return 0;
}
