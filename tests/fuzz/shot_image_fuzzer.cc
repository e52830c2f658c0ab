// Fuzz target (issue 12): a query photo as the localizer loads it, LoadShot: the
// decode (OpenCV: JPEG, PNG, ...) and the EXIF read (Exiv2) of a hostile
// or truncated file, with no intrinsics file and an empty map.
// Contract: tests/fuzz/fuzz_support.h.
#include <cstddef>
#include <cstdint>
#include <string>

#include "localizer/shot.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bimodal;  // NOLINT(google-build-using-namespace)
  const std::string path = fuzz::ScratchFile("shot", fuzz::AsText(data, size));
  fuzz::AcceptOrRefuse([&] { LoadShot(path, "", Map()); });
  return 0;
}
