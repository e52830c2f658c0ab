#include "mapper/frame_geotags.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>
#include <utility>

#include "shared/util/error.h"

namespace bimodal {
namespace {

// A tag placed on the sequence's axis: frame index, or time for video time.
struct Anchor {
  double at = 0.0;
  const GeotagRecord* record = nullptr;
};

Geotag FromRecord(const GeotagRecord& record) {
  return {record.position, record.accuracy_m.value_or(0.0), false};
}

Geotag Interpolate(const Anchor& a, const Anchor& b, double at) {
  const double t = (at - a.at) / (b.at - a.at);
  const GeotagRecord& p = *a.record;
  const GeotagRecord& q = *b.record;
  Geotag tag;
  tag.position.lat_deg = p.position.lat_deg + t * (q.position.lat_deg - p.position.lat_deg);
  tag.position.lon_deg = p.position.lon_deg + t * (q.position.lon_deg - p.position.lon_deg);
  tag.position.alt_m = p.position.alt_m + t * (q.position.alt_m - p.position.alt_m);
  // An accuracy is known only when both ends know theirs.
  tag.accuracy_m =
      p.accuracy_m && q.accuracy_m ? *p.accuracy_m + t * (*q.accuracy_m - *p.accuracy_m) : 0.0;
  tag.interpolated = true;
  return tag;
}

}  // namespace

std::vector<std::optional<Geotag>> GeotagFrames(const GeotagTable& table,
                                                const std::vector<FrameStamp>& frames) {
  std::vector<std::optional<Geotag>> tags(frames.size());
  const std::string column = GeotagKeyColumn(table.key);
  const bool video = !frames.empty() && frames.front().from_video;
  if (table.key == GeotagKey::kTime && !video) {
    throw InputError(table.file, table.header_line, column,
                     "geotags keyed by video time need a video; image folders have no time "
                     "(key them by image or frame)");
  }
  // Anchors on the axis: frame index (image and frame keys) or time.
  std::vector<Anchor> anchors;
  std::unordered_map<std::string, int> by_name;
  for (const FrameStamp& frame : frames) by_name.emplace(frame.name, frame.index);
  // Tags just outside the sequence still bracket its first and last frames;
  // at least one must fall inside it.
  const double last_time = frames.empty() ? 0.0 : frames.back().time_s;
  int inside = 0;
  for (const GeotagRecord& record : table.records) {
    if (table.key == GeotagKey::kImage) {
      const auto found = by_name.find(record.image);
      if (found != by_name.end()) anchors.push_back({static_cast<double>(found->second), &record});
      inside += found != by_name.end() ? 1 : 0;
    } else if (table.key == GeotagKey::kFrame) {
      anchors.push_back({static_cast<double>(record.frame), &record});
      inside += record.frame >= 0 && record.frame < static_cast<int64_t>(frames.size()) ? 1 : 0;
    } else {
      anchors.push_back({record.time_s, &record});
      inside += record.time_s >= 0.0 && record.time_s <= last_time + 1e-3 ? 1 : 0;
    }
  }
  if (inside == 0) {
    throw InputError(table.file, table.header_line, column,
                     "none of its " + std::to_string(table.records.size()) +
                         " geotags matches a frame of the " + std::to_string(frames.size()) +
                         "-frame input (by " + column + ")");
  }
  std::stable_sort(anchors.begin(), anchors.end(),
                   [](const Anchor& a, const Anchor& b) { return a.at < b.at; });
  for (size_t i = 0; i < frames.size(); ++i) {
    const double at = table.key == GeotagKey::kTime ? frames[i].time_s : frames[i].index;
    const auto after = std::lower_bound(anchors.begin(), anchors.end(), at,
                                        [](const Anchor& a, double v) { return a.at < v; });
    if (after != anchors.end() && std::abs(after->at - at) < 1e-6) {
      tags[i] = FromRecord(*after->record);
    } else if (after != anchors.begin() && after != anchors.end()) {
      tags[i] = Interpolate(*(after - 1), *after, at);
    }
  }
  return tags;
}

}  // namespace bimodal
