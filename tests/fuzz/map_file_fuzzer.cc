// Fuzz target (issue 12): the map file reader, DeserializeMap, given the
// input with the checksum trailer appended (WithChecksumTrailer). An accepted
// map must survive its own round trip: serialising it, reading that back and
// serialising again gives the same bytes.
// Contract: tests/fuzz/fuzz_support.h.
#include <cstddef>
#include <cstdint>
#include <string>

#include "shared/map/map_file.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bimodal;  // NOLINT(google-build-using-namespace)
  Map map;
  if (!fuzz::AcceptOrRefuse([&] {
        map = DeserializeMap(fuzz::WithChecksumTrailer(fuzz::AsText(data, size)), "fuzz.map");
      })) {
    return 0;
  }
  std::string once;
  if (!fuzz::AcceptOrRefuse([&] { once = SerializeMap(map); })) {
    fuzz::Fail("an accepted map fails Map::Check when written");
  }
  if (SerializeMap(DeserializeMap(once, "round trip")) != once) {
    fuzz::Fail("the map's round trip changes its bytes");
  }
  return 0;
}
