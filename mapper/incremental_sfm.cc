#include "mapper/incremental_sfm.h"

#include <algorithm>
#include <map>
#include <set>
#include <stdexcept>
#include <utility>

#include <opencv2/calib3d.hpp>

#include "shared/util/error.h"
#include "shared/util/log.h"
#include "shared/util/progress.h"

namespace bimodal {
namespace {

// For every image and keypoint, the keypoints of other images it was
// matched to (verified).
using Correspondences = std::vector<std::vector<std::vector<ImageObservation>>>;

Correspondences BuildCorrespondences(const Reconstruction& images,
                                     const std::vector<ImagePair>& pairs) {
  Correspondences graph(images.images.size());
  for (size_t i = 0; i < images.images.size(); ++i) {
    graph[i].resize(images.images[i].features.keypoints.size());
  }
  for (const ImagePair& pair : pairs) {
    if (pair.image1 < 0 || pair.image2 < 0 || pair.image1 == pair.image2 ||
        static_cast<size_t>(std::max(pair.image1, pair.image2)) >= images.images.size()) {
      throw std::invalid_argument("RunIncrementalSfm: a pair names an unknown image");
    }
    auto& first = graph[static_cast<size_t>(pair.image1)];
    auto& second = graph[static_cast<size_t>(pair.image2)];
    for (const FeatureMatch& m : pair.matches) {
      if (m.index1 < 0 || m.index2 < 0 || static_cast<size_t>(m.index1) >= first.size() ||
          static_cast<size_t>(m.index2) >= second.size()) {
        throw std::invalid_argument("RunIncrementalSfm: a match names an unknown keypoint");
      }
      first[static_cast<size_t>(m.index1)].push_back({pair.image2, m.index2});
      second[static_cast<size_t>(m.index2)].push_back({pair.image1, m.index1});
    }
  }
  return graph;
}

bool ObservedIn(const ReconstructionPoint& point, int image) {
  return std::any_of(point.track.begin(), point.track.end(),
                     [&](const ImageObservation& o) { return o.image == image; });
}

double LargestAngleDeg(const Reconstruction& r, const ReconstructionPoint& point) {
  std::vector<Eigen::Vector3d> centers;
  for (const ImageObservation& o : point.track) {
    centers.push_back(CameraCenterInWorld(r.images[static_cast<size_t>(o.image)].cam_from_world));
  }
  return TriangulationAngleDeg(centers, point.position);
}

// The share of the inliers (mask) that one homography explains within
// 2 px (OpenCV's RANSAC, fixed seed): near 1 for a single facade or a
// turn in place, where the five-point pose has a twin and the initial pair
// must not be taken (COLMAP's planar test on the initial pair).
double PlanarShare(const std::vector<Eigen::Vector2d>& pixels1,
                   const std::vector<Eigen::Vector2d>& pixels2, const std::vector<char>& mask) {
  std::vector<cv::Point2d> points1, points2;
  for (size_t i = 0; i < mask.size(); ++i) {
    if (!mask[i]) continue;
    points1.emplace_back(pixels1[i].x(), pixels1[i].y());
    points2.emplace_back(pixels2[i].x(), pixels2[i].y());
  }
  if (points1.size() < 4) return 1.0;
  cv::UsacParams usac;
  usac.threshold = 2.0;
  usac.confidence = 0.9999;
  usac.maxIterations = 10000;
  usac.randomGeneratorState = 1;
  cv::Mat mask_h;
  const cv::Mat h = cv::findHomography(points1, points2, mask_h, usac);
  if (h.empty()) return 0.0;
  return static_cast<double>(cv::countNonZero(mask_h)) / static_cast<double>(points1.size());
}

class Mapper {
 public:
  // `images` with nothing registered yet.
  Mapper(Reconstruction images, const Correspondences& graph, const std::vector<ImagePair>& pairs,
         const IncrementalSfmOptions& options, std::vector<ImageOutcome>* outcomes)
      : r_(std::move(images)), graph_(graph), options_(options), outcomes_(*outcomes) {
    for (const ImagePair& pair : pairs) {
      if (pair.loop) {
        loop_pairs_.insert(
            {std::min(pair.image1, pair.image2), std::max(pair.image1, pair.image2)});
      }
    }
    for (ReconstructionImage& image : r_.images) {
      image.registered = false;
      image.point_of_keypoint.assign(image.features.keypoints.size(), kNoPoint);
    }
    r_.points.clear();
    r_.next_point_id = 0;
  }

  // Two-view start from `pair`; false (with the reason logged) when its
  // geometry is unusable.
  bool Initialize(const ImagePair& pair, int component, double min_angle_deg,
                  SfmComponentReport* report) {
    std::vector<Eigen::Vector2d> pixels1, pixels2;
    for (const FeatureMatch& m : pair.matches) {
      pixels1.push_back(r_.Pixel({pair.image1, m.index1}));
      pixels2.push_back(r_.Pixel({pair.image2, m.index2}));
    }
    TwoViewOptions two_view = options_.two_view;
    two_view.seed = options_.seed;
    const TwoViewResult pose =
        EstimateRelativePose(r_.camera, pixels1, r_.camera, pixels2, two_view);
    const std::string names = r_.images[static_cast<size_t>(pair.image1)].name + " and " +
                              r_.images[static_cast<size_t>(pair.image2)].name;
    if (!pose.success) {
      LogInfo() << "initial pair " << names << " rejected: " << pose.reason;
      return false;
    }
    if (pose.median_triangulation_angle_deg < min_angle_deg) {
      LogInfo() << "initial pair " << names << " rejected: median triangulation angle "
                << pose.median_triangulation_angle_deg << " deg < " << min_angle_deg;
      return false;
    }
    const double planar = PlanarShare(pixels1, pixels2, pose.inlier_mask);
    if (planar > options_.init_max_planar_share) {
      LogInfo() << "initial pair " << names << " rejected: one homography holds " << planar
                << " of its inliers (a plane: the relative pose is ambiguous)";
      return false;
    }
    ReconstructionImage& first = r_.images[static_cast<size_t>(pair.image1)];
    ReconstructionImage& second = r_.images[static_cast<size_t>(pair.image2)];
    first.cam_from_world = Rigid3d();
    second.cam_from_world = pose.cam2_from_cam1;
    first.registered = second.registered = true;
    int points = 0;
    for (size_t i = 0; i < pair.matches.size(); ++i) {
      if (!pose.inlier_mask[i]) continue;
      points += TriangulateTrack(
                    {{pair.image1, pair.matches[i].index1}, {pair.image2, pair.matches[i].index2}})
                    ? 1
                    : 0;
    }
    if (points < options_.init_min_inliers / 2) {
      LogInfo() << "initial pair " << names << " rejected: " << points << " points triangulated of "
                << pose.num_inliers << " inliers";
      Reset(pair);
      return false;
    }
    BundleAdjust(&r_, {}, options_.bundle_adjustment);
    ++report->global_adjustments;
    FilterPoints(&r_, {}, options_.filter_max_error_px, options_.filter_min_angle_deg);
    report->initial_image1 = pair.image1;
    report->initial_image2 = pair.image2;
    report->initial_angle_deg = pose.median_triangulation_angle_deg;
    for (const int image : {pair.image1, pair.image2}) {
      outcomes_[static_cast<size_t>(image)] = {
          component, "initial pair (" + std::to_string(pose.num_inliers) +
                         " inliers, median angle " +
                         std::to_string(pose.median_triangulation_angle_deg) + " deg)"};
    }
    LogInfo() << "component " << component << ": initial pair " << names << ", " << pose.num_inliers
              << " inliers, median angle " << pose.median_triangulation_angle_deg << " deg, "
              << r_.points.size() << " points";
    return true;
  }

  // Registers images while any can be; returns how many.
  int RegisterImages(int component, SfmComponentReport* report, Progress* progress) {
    int registered = 0, since_global = 0, registered_at_retriangulation = -1;
    std::map<int, size_t> failed_at;  // image -> correspondences when it last failed
    while (true) {
      std::vector<std::pair<size_t, int>> candidates;  // (correspondences, image)
      for (size_t i = 0; i < r_.images.size(); ++i) {
        if (r_.images[i].registered || outcomes_[i].component >= 0) continue;
        const size_t count = CorrespondencesTo3d(static_cast<int>(i)).size();
        if (count < static_cast<size_t>(options_.min_registration_inliers)) continue;
        const auto failed = failed_at.find(static_cast<int>(i));
        if (failed != failed_at.end() && failed->second >= count) continue;
        candidates.emplace_back(count, static_cast<int>(i));
      }
      std::sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) {
        return a.first != b.first ? a.first > b.first : a.second < b.second;
      });
      bool any = false;
      for (const auto& [count, image] : candidates) {
        std::string reason;
        if (RegisterImage(image, &reason)) {
          outcomes_[static_cast<size_t>(image)] = {component, reason};
          any = true;
          ++registered;
          progress->Advance();
          const std::vector<int> local = LocalImages(image);
          BundleAdjust(&r_, local, options_.bundle_adjustment);
          ++report->local_adjustments;
          FilterPoints(&r_, local, options_.filter_max_error_px, options_.filter_min_angle_deg);
          if (++since_global >= options_.global_ba_every) {
            GlobalAdjust(report);
            since_global = 0;
          }
          break;
        }
        failed_at[image] = count;
        outcomes_[static_cast<size_t>(image)].reason = reason;
      }
      if (any) continue;
      // Stuck: adjust globally and retriangulate every registered image
      // (matches that failed the checks may pass with better poses), then
      // try again, while that registers more.
      if (registered == registered_at_retriangulation) break;
      registered_at_retriangulation = registered;
      Retriangulate(report);
      since_global = 0;
    }
    // Why the images left out could not join (a later component may take them).
    for (size_t i = 0; i < r_.images.size(); ++i) {
      if (r_.images[i].registered || outcomes_[i].component >= 0 ||
          failed_at.count(static_cast<int>(i)) != 0 || !HasMatches(static_cast<int>(i))) {
        continue;
      }
      outcomes_[i].reason = "not registered: its matches reach " +
                            std::to_string(CorrespondencesTo3d(static_cast<int>(i)).size()) +
                            " triangulated points, fewer than " +
                            std::to_string(options_.min_registration_inliers);
    }
    return registered;
  }

  Reconstruction& reconstruction() { return r_; }

 private:
  void Retriangulate(SfmComponentReport* report) {
    GlobalAdjust(report);
    for (size_t i = 0; i < r_.images.size(); ++i) {
      if (r_.images[i].registered) TriangulateImage(static_cast<int>(i));
    }
    GlobalAdjust(report);
  }

  void GlobalAdjust(SfmComponentReport* report) {
    BundleAdjust(&r_, {}, options_.bundle_adjustment);
    ++report->global_adjustments;
    FilterPoints(&r_, {}, options_.filter_max_error_px, options_.filter_min_angle_deg);
  }

  void Reset(const ImagePair& pair) {
    std::vector<int64_t> ids;
    for (const auto& entry : r_.points) ids.push_back(entry.first);
    for (const int64_t id : ids) r_.RemovePoint(id);
    r_.images[static_cast<size_t>(pair.image1)].registered = false;
    r_.images[static_cast<size_t>(pair.image2)].registered = false;
  }

  bool HasMatches(int image) const {
    const auto& keypoints = graph_[static_cast<size_t>(image)];
    return std::any_of(keypoints.begin(), keypoints.end(),
                       [](const auto& matches) { return !matches.empty(); });
  }

  // (keypoint of `image`, point id) for each distinct point its matches to
  // registered images reach.
  // With `sequential_only`, loop pairs are left out.
  std::vector<std::pair<int, int64_t>> CorrespondencesTo3d(int image,
                                                           bool sequential_only = false) const {
    std::vector<std::pair<int, int64_t>> out;
    const auto& keypoints = graph_[static_cast<size_t>(image)];
    for (size_t k = 0; k < keypoints.size(); ++k) {
      std::set<int64_t> seen;
      for (const ImageObservation& o : keypoints[k]) {
        const ReconstructionImage& other = r_.images[static_cast<size_t>(o.image)];
        if (!other.registered) continue;
        if (sequential_only &&
            loop_pairs_.count({std::min(image, o.image), std::max(image, o.image)}) != 0) {
          continue;
        }
        const int64_t id = other.point_of_keypoint[static_cast<size_t>(o.keypoint)];
        if (id != kNoPoint && seen.insert(id).second) out.emplace_back(static_cast<int>(k), id);
      }
    }
    return out;
  }

  // P3P RANSAC on the matches of sequential pairs first, so that a loop
  // candidate matched on repeated structure (the same shop front twice)
  // cannot pull the pose; on all matches when those are too few or fail.
  bool RegisterImage(int image, std::string* reason) {
    const std::vector<std::pair<int, int64_t>> sequential = CorrespondencesTo3d(image, true);
    if (sequential.size() >= static_cast<size_t>(options_.min_registration_inliers) &&
        RegisterFrom(image, sequential, "sequential", reason)) {
      return true;
    }
    return RegisterFrom(image, CorrespondencesTo3d(image), "all", reason);
  }

  bool RegisterFrom(int image, const std::vector<std::pair<int, int64_t>>& pairs,
                    const std::string& which, std::string* reason) {
    std::vector<Eigen::Vector2d> pixels;
    std::vector<Eigen::Vector3d> points;
    for (const auto& [keypoint, id] : pairs) {
      pixels.push_back(r_.Pixel({image, keypoint}));
      points.push_back(r_.points.at(id).position);
    }
    AbsolutePoseOptions absolute = options_.absolute_pose;
    absolute.ransac.seed = options_.seed + static_cast<uint64_t>(image);
    absolute.estimate_covariance = false;
    const AbsolutePoseResult pose = EstimateAbsolutePose(r_.camera, pixels, points, absolute);
    if (!pose.success ||
        pose.num_inliers < static_cast<size_t>(options_.min_registration_inliers)) {
      *reason = "not registered: " + std::to_string(pairs.size()) + " 2D-3D correspondences, " +
                (pose.success ? std::to_string(pose.num_inliers) + " inliers, fewer than " +
                                    std::to_string(options_.min_registration_inliers)
                              : pose.reason);
      return false;
    }
    ReconstructionImage& target = r_.images[static_cast<size_t>(image)];
    target.cam_from_world = pose.cam_from_world;
    target.registered = true;
    for (size_t i = 0; i < pairs.size(); ++i) {
      if (!pose.inlier_mask[i]) continue;
      const auto& [keypoint, id] = pairs[i];
      if (target.point_of_keypoint[static_cast<size_t>(keypoint)] != kNoPoint) continue;
      if (ObservedIn(r_.points.at(id), image)) continue;
      r_.AddObservation(id, {image, keypoint});
    }
    TriangulateImage(image);
    *reason = "registered by P3P: " + std::to_string(pose.num_inliers) + " of " +
              std::to_string(pairs.size()) + " 2D-3D correspondences (" + which + " pairs), " +
              std::to_string(pose.rms_error_px) + " px rms";
    return true;
  }

  // New points (and extended tracks) from the matches of `image`'s free
  // keypoints to registered images.
  void TriangulateImage(int image) {
    ReconstructionImage& target = r_.images[static_cast<size_t>(image)];
    const auto& keypoints = graph_[static_cast<size_t>(image)];
    for (size_t k = 0; k < keypoints.size(); ++k) {
      if (target.point_of_keypoint[k] != kNoPoint) continue;
      const ImageObservation self{image, static_cast<int>(k)};
      std::vector<ImageObservation> free_views{self};
      std::set<int> images_used{image};
      int64_t existing = kNoPoint;
      for (const ImageObservation& o : keypoints[k]) {
        const ReconstructionImage& other = r_.images[static_cast<size_t>(o.image)];
        if (!other.registered || images_used.count(o.image) != 0) continue;
        const int64_t id = other.point_of_keypoint[static_cast<size_t>(o.keypoint)];
        if (id == kNoPoint) {
          free_views.push_back(o);
          images_used.insert(o.image);
        } else if (existing == kNoPoint) {
          existing = id;
        }
      }
      // A match that has a point already: continue its track when the point
      // reprojects well here.
      if (existing != kNoPoint) {
        const ReconstructionPoint& point = r_.points.at(existing);
        if (!ObservedIn(point, image) &&
            r_.ReprojectionError(point, self) <= options_.triangulation.max_reprojection_error_px) {
          r_.AddObservation(existing, self);
        }
        continue;
      }
      if (free_views.size() < 2) continue;
      if (!TriangulateTrack(free_views)) {
        // An outlier among several views spoils the whole; the best single
        // pair may still pass.
        for (size_t v = 1; v < free_views.size() && free_views.size() > 2; ++v) {
          if (TriangulateTrack({self, free_views[v]})) break;
        }
      }
    }
  }

  bool TriangulateTrack(const std::vector<ImageObservation>& track) {
    // A keypoint matched to two others of one image (possible across pairs)
    // keeps the point it has.
    for (const ImageObservation& o : track) {
      if (r_.images[static_cast<size_t>(o.image)]
              .point_of_keypoint[static_cast<size_t>(o.keypoint)] != kNoPoint) {
        return false;
      }
    }
    std::vector<const Camera*> cameras;
    std::vector<Rigid3d> poses;
    std::vector<Eigen::Vector2d> pixels;
    for (const ImageObservation& o : track) {
      cameras.push_back(&r_.camera);
      poses.push_back(r_.images[static_cast<size_t>(o.image)].cam_from_world);
      pixels.push_back(r_.Pixel(o));
    }
    const TriangulationResult result =
        TriangulateAndCheck(cameras, poses, pixels, options_.triangulation);
    if (!result.ok()) return false;
    r_.AddPoint(result.point_in_world, track);
    return true;
  }

  // The new image and the registered images sharing the most points with it.
  std::vector<int> LocalImages(int image) const {
    std::map<int, int> shared;
    for (const int64_t id : r_.images[static_cast<size_t>(image)].point_of_keypoint) {
      if (id == kNoPoint) continue;
      for (const ImageObservation& o : r_.points.at(id).track) {
        if (o.image != image) ++shared[o.image];
      }
    }
    std::vector<std::pair<int, int>> ranked;  // (-shared, image)
    for (const auto& [other, count] : shared) ranked.emplace_back(-count, other);
    std::sort(ranked.begin(), ranked.end());
    std::vector<int> local{image};
    for (size_t i = 0;
         i < ranked.size() && local.size() < static_cast<size_t>(options_.local_ba_images); ++i) {
      local.push_back(ranked[i].second);
    }
    return local;
  }

  Reconstruction r_;
  const Correspondences& graph_;
  std::set<std::pair<int, int>> loop_pairs_;  // (smaller, larger) image
  const IncrementalSfmOptions& options_;
  std::vector<ImageOutcome>& outcomes_;
};

double MeanErrorPx(const Reconstruction& r) {
  double sum = 0.0;
  size_t n = 0;
  for (const auto& entry : r.points) {
    for (const ImageObservation& o : entry.second.track) {
      sum += r.ReprojectionError(entry.second, o);
      ++n;
    }
  }
  return n > 0 ? sum / static_cast<double>(n) : 0.0;
}

void Summarize(const Reconstruction& r, SfmComponentReport* report) {
  report->images = r.NumRegistered();
  report->points = r.points.size();
  report->mean_error_px = MeanErrorPx(r);
}

}  // namespace

void IncrementalSfmOptions::Check() const {
  two_view.Check();
  absolute_pose.Check();
  triangulation.Check();
  bundle_adjustment.Check();
  CheckOption(init_min_inliers >= 8, "sfm init_min_inliers must be >= 8");
  CheckOption(init_min_angle_deg >= 0 && init_min_angle_deg < 90,
              "sfm init_min_angle_deg must be in [0, 90)");
  CheckOption(init_fallback_angle_deg >= 0 && init_fallback_angle_deg <= init_min_angle_deg,
              "sfm init_fallback_angle_deg must be in [0, init_min_angle_deg]");
  CheckOption(min_registration_inliers >= 4, "sfm min_registration_inliers must be >= 4");
  CheckOption(filter_max_error_px > 0, "sfm filter_max_error_px must be > 0");
  CheckOption(filter_min_angle_deg >= 0 && filter_min_angle_deg < 90,
              "sfm filter_min_angle_deg must be in [0, 90)");
  CheckOption(local_ba_images >= 1, "sfm local_ba_images must be >= 1");
  CheckOption(global_ba_every >= 1, "sfm global_ba_every must be >= 1");
  CheckOption(min_component_images >= 2, "sfm min_component_images must be >= 2");
}

size_t FilterPoints(Reconstruction* reconstruction, const std::vector<int>& images,
                    double max_error_px, double min_angle_deg) {
  std::set<int64_t> ids;
  if (images.empty()) {
    for (const auto& entry : reconstruction->points) ids.insert(entry.first);
  } else {
    for (const int image : images) {
      for (const int64_t id :
           reconstruction->images[static_cast<size_t>(image)].point_of_keypoint) {
        if (id != kNoPoint) ids.insert(id);
      }
    }
  }
  size_t removed = 0;
  for (const int64_t id : ids) {
    const auto it = reconstruction->points.find(id);
    if (it == reconstruction->points.end()) continue;
    std::vector<ImageObservation> bad;
    for (const ImageObservation& o : it->second.track) {
      if (!(reconstruction->ReprojectionError(it->second, o) <= max_error_px)) bad.push_back(o);
    }
    for (const ImageObservation& o : bad) {
      if (reconstruction->points.count(id) == 0) break;
      reconstruction->RemoveObservation(id, o);
      ++removed;
    }
    const auto kept = reconstruction->points.find(id);
    if (kept != reconstruction->points.end() &&
        LargestAngleDeg(*reconstruction, kept->second) < min_angle_deg) {
      removed += kept->second.track.size();
      reconstruction->RemovePoint(id);
    }
  }
  return removed;
}

IncrementalSfmResult RunIncrementalSfm(const Reconstruction& images,
                                       const std::vector<ImagePair>& pairs,
                                       const IncrementalSfmOptions& options) {
  options.Check();
  IncrementalSfmResult result;
  result.outcomes.assign(images.images.size(), {-1, "not registered: no verified pair reaches it"});
  const Correspondences graph = BuildCorrespondences(images, pairs);
  std::vector<const ImagePair*> by_inliers;
  for (const ImagePair& pair : pairs) {
    if (pair.matches.size() >= static_cast<size_t>(options.init_min_inliers)) {
      by_inliers.push_back(&pair);
    }
  }
  // Sequential pairs first (a loop candidate may be repeated structure),
  // each kind by inliers.
  std::stable_sort(by_inliers.begin(), by_inliers.end(),
                   [](const ImagePair* a, const ImagePair* b) {
                     return a->loop != b->loop ? !a->loop : a->matches.size() > b->matches.size();
                   });
  Progress progress("images registered (components kept)", images.images.size());
  std::set<std::pair<int, int>> tried;
  std::vector<std::pair<Reconstruction, SfmComponentReport>> found;
  double min_angle_deg = options.init_min_angle_deg;
  while (true) {
    const int component = static_cast<int>(found.size());
    Mapper mapper(images, graph, pairs, options, &result.outcomes);
    SfmComponentReport report;
    bool started = false;
    for (const ImagePair* pair : by_inliers) {
      if (result.outcomes[static_cast<size_t>(pair->image1)].component >= 0 ||
          result.outcomes[static_cast<size_t>(pair->image2)].component >= 0 ||
          !tried.insert({pair->image1, pair->image2}).second) {
        continue;
      }
      if (mapper.Initialize(*pair, component, min_angle_deg, &report)) {
        started = true;
        break;
      }
    }
    if (!started && found.empty() && min_angle_deg > options.init_fallback_angle_deg) {
      // Forward motion (a walk, a drive) gives small median angles: no
      // component yet, so try again with the fallback angle.
      LogInfo() << "no initial pair reaches a median angle of " << min_angle_deg
                << " deg; trying again with " << options.init_fallback_angle_deg << " deg";
      min_angle_deg = options.init_fallback_angle_deg;
      tried.clear();
      continue;
    }
    if (!started) break;
    progress.Advance(2);
    mapper.RegisterImages(component, &report, &progress);  // ends adjusted and retriangulated
    Reconstruction& r = mapper.reconstruction();
    Summarize(r, &report);
    if (report.images < options.min_component_images) {
      // Too small to keep: its images are free for the components after it.
      for (ImageOutcome& outcome : result.outcomes) {
        if (outcome.component != component) continue;
        outcome = {-1, "its component had " + std::to_string(report.images) +
                           " images, fewer than " + std::to_string(options.min_component_images)};
      }
      continue;
    }
    LogInfo() << "component " << component << ": " << report.images << " images, " << report.points
              << " points, mean error " << report.mean_error_px << " px";
    found.emplace_back(std::move(r), report);
  }
  progress.Finish();
  // Largest first.
  std::vector<size_t> order(found.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    const auto& x = found[a].second;
    const auto& y = found[b].second;
    return x.images != y.images ? x.images > y.images : x.points > y.points;
  });
  std::vector<int> new_index(found.size(), -1);
  for (const size_t i : order) {
    new_index[i] = static_cast<int>(result.components.size());
    result.components.push_back(std::move(found[i].first));
    result.reports.push_back(found[i].second);
  }
  for (ImageOutcome& outcome : result.outcomes) {
    if (outcome.component >= 0)
      outcome.component = new_index[static_cast<size_t>(outcome.component)];
  }
  if (result.components.empty()) {
    result.reason = by_inliers.empty() ? "no linked key-frame pair has " +
                                             std::to_string(options.init_min_inliers) +
                                             " matches for an initial pair"
                                       : "no initial pair had a usable relative pose (see the log)";
  }
  return result;
}

}  // namespace bimodal
