// Fuzz target (issue 12): the COLMAP text model reader, ReadColmapText. The input
// holds the three files, cameras.txt, images.txt and points3D.txt, in that
// order, separated by form feeds (a missing part is an empty file).
// Contract: tests/fuzz/fuzz_support.h.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "shared/map/colmap_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bimodal;  // NOLINT(google-build-using-namespace)
  std::string_view rest = fuzz::AsText(data, size);
  for (const char* name : {"cameras.txt", "images.txt", "points3D.txt"}) {
    const size_t end = std::min(rest.find('\f'), rest.size());
    fuzz::ScratchFile(name, rest.substr(0, end));
    rest.remove_prefix(std::min(end + 1, rest.size()));
  }
  fuzz::AcceptOrRefuse([&] { ReadColmapText(fuzz::ScratchFolder()); });
  return 0;
}
