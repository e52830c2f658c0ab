// Fuzz target (issue 12): a reference video as the mapper reads it,
// FrameSource over a hostile or truncated file: OpenCV's FFmpeg backend
// probes the container from its bytes, then the frames are decoded one at a
// time (at most 30 per input, so that a long valid video does not stall the
// fuzzer). FFmpeg itself is the system's, not instrumented: the finding
// this target can make is in the project's code around it (a crash, an
// uncaught exception, a frame the mapper would take that breaks its
// contract: empty, not 8-bit BGR, over the pixel limit, or out of order).
// Contract: tests/fuzz/fuzz_support.h.
#include <cstddef>
#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "mapper/frames.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

constexpr int kMaxFrames = 30;
constexpr int64_t kMaxImagePixels = 4096 * 4096;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bimodal;  // NOLINT(google-build-using-namespace)
  const std::string path = fuzz::ScratchFile("video", fuzz::AsText(data, size));
  fuzz::AcceptOrRefuse([&] {
    FrameSource source(path, kMaxImagePixels);
    Frame frame;
    for (int i = 0; i < kMaxFrames && source.Next(&frame); ++i) {
      if (frame.image.empty() || frame.image.type() != CV_8UC3) {
        fuzz::Fail("a frame is empty or not 8-bit BGR");
      }
      if (static_cast<int64_t>(frame.image.cols) * frame.image.rows > kMaxImagePixels) {
        fuzz::Fail("a frame over the pixel limit was handed on");
      }
      if (frame.index != i) fuzz::Fail("frame indices out of order");
    }
  });
  return 0;
}
