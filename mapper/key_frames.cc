#include "mapper/key_frames.h"

#include <string>
#include <vector>

#include "shared/util/error.h"

namespace bimodal {

void KeyFrameOptions::Check() const {
  CheckOption(min_shared_last >= 1, "key frames: min_shared_last (M) must be >= 1");
  CheckOption(min_shared_before >= 0, "key frames: min_shared_before (N) must be >= 0");
  CheckOption(patience >= 0, "key frames: patience must be >= 0 (0: no limit)");
}

std::vector<KeyFrameChoice> SelectKeyFrames(
    int num_frames, const std::function<int(int, int)>& shared, const KeyFrameOptions& options,
    const std::function<void(const KeyFrameChoice&)>& on_key_frame) {
  return SelectKeyFrames([num_frames](int frame) { return frame < num_frames; }, shared, options,
                         on_key_frame);
}

std::vector<KeyFrameChoice> SelectKeyFrames(
    const std::function<bool(int)>& has_frame, const std::function<int(int, int)>& shared,
    const KeyFrameOptions& options,
    const std::function<void(const KeyFrameChoice&)>& on_key_frame) {
  options.Check();
  std::vector<KeyFrameChoice> keys;
  if (!has_frame(0)) return keys;
  keys.push_back({0, -1, -1, false, "first frame"});
  if (on_key_frame) on_key_frame(keys.back());
  if (options.every_frame) {
    for (int frame = 1; has_frame(frame); ++frame) {
      keys.push_back({frame, -1, -1, false, "every frame is a key frame (every_frame)"});
      if (on_key_frame) on_key_frame(keys.back());
    }
    return keys;
  }
  while (has_frame(keys.back().frame + 1)) {
    const int last = keys.back().frame;
    // A segment starts afresh: its first key frame has none before it.
    const int before =
        keys.size() >= 2 && !keys.back().new_segment ? keys[keys.size() - 2].frame : -1;
    KeyFrameChoice best;
    best.frame = -1;
    int failures = 0;
    int first_last = -1, first_before = -1;  // counts of frame last + 1
    int stopped_at = -1;  // after the last frame checked; -1: none stopped the search
    for (int frame = last + 1; has_frame(frame); ++frame) {
      const int with_last = shared(last, frame);
      const int with_before = before >= 0 ? shared(before, frame) : -1;
      if (frame == last + 1) first_last = with_last, first_before = with_before;
      const bool passes = with_last >= options.min_shared_last &&
                          (before < 0 || with_before >= options.min_shared_before);
      if (passes) {
        best = {frame, with_last, with_before, false, ""};
        failures = 0;
      } else if (++failures >= options.patience && options.patience > 0) {
        stopped_at = frame + 1;
        break;
      }
    }
    if (best.frame < 0 && first_last >= options.min_shared_last) {
      // Only N fails (the key frame before is out of sight already): the
      // smallest step, still linked to the last key frame.
      best = {last + 1, first_last, first_before, false, ""};
      best.reason = "no frame shares >= " + std::to_string(options.min_shared_before) +
                    " points with key frame " + std::to_string(before) + " (frame " +
                    std::to_string(last + 1) + ": " + std::to_string(first_before) +
                    "); the next frame, sharing " + std::to_string(first_last) +
                    " with key frame " + std::to_string(last);
    } else if (best.frame < 0) {
      best = {last + 1, first_last, first_before, true, ""};
      best.reason = "new segment: frame " + std::to_string(last + 1) + " shares " +
                    std::to_string(first_last) + " points with key frame " + std::to_string(last) +
                    " (M = " + std::to_string(options.min_shared_last) + ")" +
                    (before >= 0 ? " and " + std::to_string(first_before) + " with key frame " +
                                       std::to_string(before) +
                                       " (N = " + std::to_string(options.min_shared_before) + ")"
                                 : "");
    } else {
      best.reason = "furthest frame sharing >= " + std::to_string(options.min_shared_last) +
                    " points with key frame " + std::to_string(last) + " (" +
                    std::to_string(best.shared_last) + ")" +
                    (before >= 0 ? " and >= " + std::to_string(options.min_shared_before) +
                                       " with key frame " + std::to_string(before) + " (" +
                                       std::to_string(best.shared_before) + ")"
                                 : "") +
                    (stopped_at >= 0 && has_frame(stopped_at)
                         ? "; frames up to " + std::to_string(stopped_at - 1) + " checked"
                         : "; checked to the last frame");
    }
    keys.push_back(best);
    if (on_key_frame) on_key_frame(keys.back());
  }
  return keys;
}

}  // namespace bimodal
