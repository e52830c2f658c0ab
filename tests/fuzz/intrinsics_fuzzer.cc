// Fuzz target (issue 12): the intrinsics reader, ReadIntrinsics (cv::FileStorage: YAML,
// JSON or XML, told apart by content).
// Contract: tests/fuzz/fuzz_support.h.
#include <cstddef>
#include <cstdint>
#include <string>

#include "shared/camera/intrinsics_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bimodal;  // NOLINT(google-build-using-namespace)
  const std::string path = fuzz::ScratchFile("intrinsics", fuzz::AsText(data, size));
  fuzz::AcceptOrRefuse([&] { ReadIntrinsics(path); });
  return 0;
}
