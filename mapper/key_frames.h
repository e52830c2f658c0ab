// The paper's key-frame rule (3.1): the first frame is a key frame; the next
// one is the frame furthest along that still shares at least M interest
// points with the last key frame and at least N with the key frame before
// it: the most camera motion that still matches, so that consecutive key
// frames have both baseline and overlap.
//
// "Shares" is a count the caller supplies (the mapper: verified matches).
// The search for the next key frame goes on while frames keep passing and
// stops once `patience` frames in a row fail (default 30); with patience 0
// every later frame is tried, to the end of the sequence, the rule taken
// literally. That costs one or two counts per frame per key frame, which is
// quadratic on a long video, and on a route that comes back to a place
// (the city's loops) the literal rule jumps to the return visit and skips
// everything between; a finite patience keeps the key frames in sequence.
// A camera that turns and looks back within `patience` frames passes again.

// When no later frame passes, the next frame becomes the key frame anyway:
// still linked when it shares M points with the last key frame (only N
// failed), else starting a new segment (the N condition then restarts too),
// so that a break in the video never stops the selection.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace bimodal {

struct KeyFrameOptions {
  // The paper leaves M and N open. On the simulator's sample (640 x 480,
  // about 1500 features a frame) 100 and 30 leave links too thin for
  // reconstruction (three components); 200 and 60 give one.
  int min_shared_last = 200;   // M
  int min_shared_before = 60;  // N (no condition for the second key frame)
  int patience = 30;           // failing frames in a row that end a search; 0: no limit
  // Every frame a key frame, the rule aside: for image collections whose
  // neighbours are far apart already (fountain-P11, a ring around an object).
  bool every_frame = false;
  void Check() const;  // throws ConfigError naming the field
};

struct KeyFrameChoice {
  int frame = 0;
  int shared_last = -1;    // with the previous key frame (-1: first key frame)
  int shared_before = -1;  // with the one before it (-1: none)
  bool new_segment = false;
  std::string reason;  // why this frame, for the log
};

// Key frames of the frames 0, 1, ... for which `has_frame` is true (it must
// be true for a prefix: a stream read as the rule asks, its length unknown
// until its end), in order. `shared(a, b)` counts the points frames a < b
// share; it is called only for pairs the rule needs: each frame after the
// last key frame against it and the key frame before it, so no frame before
// the last key frame is asked for again, except key frames (streaming).
// `on_key_frame`, when given, hears of each key frame as it is chosen (for
// progress, the log, and releasing what the rule will not ask for again).
std::vector<KeyFrameChoice> SelectKeyFrames(
    const std::function<bool(int)>& has_frame, const std::function<int(int, int)>& shared,
    const KeyFrameOptions& options,
    const std::function<void(const KeyFrameChoice&)>& on_key_frame = nullptr);

// The same for frames 0 .. num_frames - 1.
std::vector<KeyFrameChoice> SelectKeyFrames(
    int num_frames, const std::function<int(int, int)>& shared, const KeyFrameOptions& options,
    const std::function<void(const KeyFrameChoice&)>& on_key_frame = nullptr);

}  // namespace bimodal
