#include "mapper/reconstruction.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace bimodal {

int64_t Reconstruction::AddPoint(const Eigen::Vector3d& position,
                                 const std::vector<ImageObservation>& track) {
  const int64_t id = next_point_id++;
  ReconstructionPoint& point = points[id];
  point.position = position;
  for (const ImageObservation& observation : track) AddObservation(id, observation);
  return id;
}

void Reconstruction::AddObservation(int64_t point_id, const ImageObservation& observation) {
  int64_t& slot = images.at(static_cast<size_t>(observation.image))
                      .point_of_keypoint.at(static_cast<size_t>(observation.keypoint));
  if (slot != kNoPoint) throw std::logic_error("AddObservation: the keypoint has a point already");
  slot = point_id;
  points.at(point_id).track.push_back(observation);
}

void Reconstruction::RemoveObservation(int64_t point_id, const ImageObservation& observation) {
  ReconstructionPoint& point = points.at(point_id);
  auto& track = point.track;
  const auto it = std::find_if(track.begin(), track.end(), [&](const ImageObservation& o) {
    return o.image == observation.image && o.keypoint == observation.keypoint;
  });
  if (it == track.end()) return;
  images[static_cast<size_t>(it->image)].point_of_keypoint[static_cast<size_t>(it->keypoint)] =
      kNoPoint;
  track.erase(it);
  if (track.size() < 2) RemovePoint(point_id);
}

void Reconstruction::RemovePoint(int64_t point_id) {
  const auto it = points.find(point_id);
  if (it == points.end()) return;
  for (const ImageObservation& o : it->second.track) {
    images[static_cast<size_t>(o.image)].point_of_keypoint[static_cast<size_t>(o.keypoint)] =
        kNoPoint;
  }
  points.erase(it);
}

void Reconstruction::DeregisterImage(int image) {
  ReconstructionImage& target = images.at(static_cast<size_t>(image));
  for (size_t k = 0; k < target.point_of_keypoint.size(); ++k) {
    const int64_t id = target.point_of_keypoint[k];
    if (id != kNoPoint) RemoveObservation(id, {image, static_cast<int>(k)});
  }
  target.registered = false;
}

Eigen::Vector2d Reconstruction::Pixel(const ImageObservation& observation) const {
  const Keypoint& k = images[static_cast<size_t>(observation.image)]
                          .features.keypoints[static_cast<size_t>(observation.keypoint)];
  return {k.x, k.y};
}

double Reconstruction::ReprojectionError(const ReconstructionPoint& point,
                                         const ImageObservation& observation) const {
  const Eigen::Vector3d in_cam =
      images[static_cast<size_t>(observation.image)].cam_from_world * point.position;
  if (in_cam.z() <= 0.0) return std::numeric_limits<double>::infinity();
  return (camera.Project(in_cam) - Pixel(observation)).norm();
}

int Reconstruction::NumRegistered() const {
  return static_cast<int>(std::count_if(images.begin(), images.end(),
                                        [](const ReconstructionImage& i) { return i.registered; }));
}

}  // namespace bimodal
