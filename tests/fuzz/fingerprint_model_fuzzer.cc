// Fuzz target (issue 12): the fingerprint model reader,
// FingerprintModel::Deserialize, given the input with the checksum trailer
// appended (WithChecksumTrailer); an accepted model must survive its round trip.
// Contract: tests/fuzz/fuzz_support.h.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "localizer/fingerprint.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bimodal;  // NOLINT(google-build-using-namespace)
  std::optional<FingerprintModel> model;
  if (!fuzz::AcceptOrRefuse([&] {
        model = FingerprintModel::Deserialize(fuzz::WithChecksumTrailer(fuzz::AsText(data, size)),
                                              "fuzz.fp");
      })) {
    return 0;
  }
  const std::string once = model->Serialize();
  if (FingerprintModel::Deserialize(once, "round trip").Serialize() != once) {
    fuzz::Fail("the fingerprint's round trip changes its bytes");
  }
  return 0;
}
