// Fuzz target (issue 12): the result files tools/evaluate scores (JSON Lines
// of the localizer, FORMATS.md "Localization result"), ScoreResults against a
// fixed truth of three reports. The scores of an accepted file must be
// finite where placed. Contract: tests/fuzz/fuzz_support.h.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "tests/fuzz/fuzz_support.h"
#include "tools/eval/metrics.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bimodal;  // NOLINT(google-build-using-namespace)
  static const std::vector<TruthRecord> truth = {
      {"r0", {43.4723, -80.5448, 0.0}, std::nullopt, std::nullopt, 2},
      {"r1", {43.4725, -80.5450, 0.0}, std::string("t1"), 12.5, 3},
      {"s0000", {-89.9, 179.9, 0.0}, std::nullopt, std::nullopt, 4}};
  const std::string path = fuzz::ScratchFile("results.jsonl", fuzz::AsText(data, size));
  std::vector<ScoredEstimate> scored;
  int64_t without_truth = 0;
  if (!fuzz::AcceptOrRefuse([&] { scored = ScoreResults(path, truth, "fused", &without_truth); })) {
    return 0;
  }
  for (const ScoredEstimate& estimate : scored) {
    if (estimate.status != "failed" && !std::isfinite(estimate.error_m)) {
      fuzz::Fail("a placed estimate of " + estimate.report_id + " has a non-finite error");
    }
  }
  SummarizeByMethod(scored);
  return 0;
}
