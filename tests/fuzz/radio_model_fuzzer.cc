// Fuzz target (issue 12): the radio model file (JSON), ParseRadioModel.
// Contract: tests/fuzz/fuzz_support.h.
#include <cstddef>
#include <cstdint>
#include <string>

#include "shared/radio/model_file.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bimodal;  // NOLINT(google-build-using-namespace)
  fuzz::AcceptOrRefuse(
      [&] { ParseRadioModel(std::string(fuzz::AsText(data, size)), "model.json"); });
  return 0;
}
