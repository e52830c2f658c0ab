// Fuzz target (issue 12): the map file reader, given the input with the
// checksum trailer appended (WithChecksumTrailer), both from memory
// (DeserializeMap) and from a file (ReadMap, through FileByteSource's small
// buffer); the two must agree: the same error (field with its offset, and
// message), or maps with the same bytes. An accepted map must survive its
// own round trip: serialising it, reading that back and serialising again
// gives the same bytes.
// Contract: tests/fuzz/fuzz_support.h.
#include <cstddef>
#include <cstdint>
#include <string>

#include "shared/map/map_file.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

// The error's field and message, or "" when `read` accepted the input.
template <typename Read>
std::string Refusal(Read&& read) {
  try {
    read();
  } catch (const bimodal::InputError& error) {
    return error.field() + ": " + error.message();
  }
  return "";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bimodal;  // NOLINT(google-build-using-namespace)
  const std::string bytes = fuzz::WithChecksumTrailer(fuzz::AsText(data, size));
  const std::string path = fuzz::ScratchFile("fuzz.map", bytes);
  Map map, from_file;
  const std::string refused = Refusal([&] { map = DeserializeMap(bytes, path); });
  if (Refusal([&] { from_file = ReadMap(path); }) != refused) {
    fuzz::Fail("ReadMap and DeserializeMap disagree on the same bytes");
  }
  if (!refused.empty()) return 0;
  std::string once;
  if (!fuzz::AcceptOrRefuse([&] { once = SerializeMap(map); })) {
    fuzz::Fail("an accepted map fails Map::Check when written");
  }
  if (SerializeMap(from_file) != once) fuzz::Fail("ReadMap reads another map than DeserializeMap");
  if (SerializeMap(DeserializeMap(once, "round trip")) != once) {
    fuzz::Fail("the map's round trip changes its bytes");
  }
  return 0;
}
