#include "mapper/bundle_adjustment.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "shared/camera/project.h"
#include "shared/util/error.h"

namespace bimodal {
namespace {

// DistortNormalized reads 8 coefficients; the camera's 0, 4, 5 or 8 are padded
// with zeros, and the padding is held constant.
constexpr int kNumCoefficients = 8;
using Coefficients = std::array<double, kNumCoefficients>;

// Below this fraction of the largest distance from the anchor, a camera
// centre counts as the anchor's own and cannot carry the scale.
constexpr double kCoincidentCentreFraction = 1e-6;

// Priors whose centres' second principal spread is below this fraction of
// the first lie near one line, which leaves the roll about it to the
// upright prior (GeoRegisterOptions::straight_ratio's default).
constexpr double kStraightPriorRatio = 0.1;
// The upright prior holds the roll about that line when the cameras' x axes
// cross it: the mean of their squared component across it (horizontally) at
// least this (about 6 degrees off the line).
constexpr double kMinUprightLeverage = 0.01;
constexpr double kPi = 3.14159265358979323846;

template <typename T>
using Vector3 = Eigen::Matrix<T, 3, 1>;

// The pixel of a world point (ProjectToPixel) for a pose parameterised by its rotation
// (cam_from_world, Eigen's [x y z w]) and its centre in the world:
// point_in_cam = R (X - C). `k`: 8 distortion coefficients, or nullptr for
// none. False when the point is not in front of the camera, which makes Ceres
// reject the step.
template <typename T>
bool WorldToPixel(const T* rotation, const T* center, const T* point, const T& fx, const T& fy,
                  const T& cx, const T& cy, const T* k, T* pixel) {
  const Eigen::Map<const Eigen::Quaternion<T>> cam_from_world(rotation);
  const Vector3<T> in_cam =
      cam_from_world * (Eigen::Map<const Vector3<T>>(point) - Eigen::Map<const Vector3<T>>(center));
  if (!(in_cam.z() > T(0.0))) return false;
  ProjectToPixel(in_cam.data(), fx, fy, cx, cy, k, pixel);
  return true;
}

// Reprojection error with the intrinsics held fixed (a calibrated camera).
class FixedCameraCost {
 public:
  FixedCameraCost(const Camera& camera, const Eigen::Vector2d& pixel)
      : fx_(camera.fx),
        fy_(camera.fy),
        cx_(camera.cx),
        cy_(camera.cy),
        distorted_(camera.HasDistortion()),
        pixel_(pixel) {
    std::copy_n(camera.distortion.begin(),
                std::min(camera.distortion.size(), static_cast<size_t>(kNumCoefficients)),
                k_.begin());
  }

  static ceres::CostFunction* Create(const Camera& camera, const Eigen::Vector2d& pixel) {
    return new ceres::AutoDiffCostFunction<FixedCameraCost, 2, 4, 3, 3>(
        new FixedCameraCost(camera, pixel));
  }

  template <typename T>
  bool operator()(const T* rotation, const T* center, const T* point, T* residual) const {
    std::array<T, kNumCoefficients> k;
    for (int i = 0; i < kNumCoefficients; ++i) k[i] = T(k_[i]);
    T pixel[2];
    if (!WorldToPixel(rotation, center, point, T(fx_), T(fy_), T(cx_), T(cy_),
                      distorted_ ? k.data() : nullptr, pixel)) {
      return false;
    }
    residual[0] = pixel[0] - pixel_.x();
    residual[1] = pixel[1] - pixel_.y();
    return true;
  }

 private:
  double fx_, fy_, cx_, cy_;
  bool distorted_;
  Coefficients k_{};
  Eigen::Vector2d pixel_;
};

// Reprojection error with the intrinsics as parameters: the focal length fx
// (fy = fx * aspect, the aspect ratio of the start held), the principal point
// (cx, cy) and the 8 padded distortion coefficients.
class RefinedCameraCost {
 public:
  RefinedCameraCost(double aspect, const Eigen::Vector2d& pixel) : aspect_(aspect), pixel_(pixel) {}

  static ceres::CostFunction* Create(double aspect, const Eigen::Vector2d& pixel) {
    return new ceres::AutoDiffCostFunction<RefinedCameraCost, 2, 4, 3, 3, 1, 2, kNumCoefficients>(
        new RefinedCameraCost(aspect, pixel));
  }

  template <typename T>
  bool operator()(const T* rotation, const T* center, const T* point, const T* focal,
                  const T* principal_point, const T* k, T* residual) const {
    T pixel[2];
    if (!WorldToPixel(rotation, center, point, focal[0], focal[0] * aspect_, principal_point[0],
                      principal_point[1], k, pixel)) {
      return false;
    }
    residual[0] = pixel[0] - pixel_.x();
    residual[1] = pixel[1] - pixel_.y();
    return true;
  }

 private:
  double aspect_;
  Eigen::Vector2d pixel_;
};

// A camera-centre prior in sigmas: (C - prior) / sigma, with the horizontal
// sigma for x and y and the vertical one for z (the world is ENU once
// geo-registered).
class CenterPriorCost {
 public:
  CenterPriorCost(const Eigen::Vector3d& prior, const Eigen::Vector3d& sigma)
      : prior_(prior), inverse_sigma_(sigma.cwiseInverse()) {}

  static ceres::CostFunction* Create(const Eigen::Vector3d& prior, const Eigen::Vector3d& sigma) {
    return new ceres::AutoDiffCostFunction<CenterPriorCost, 3, 3>(
        new CenterPriorCost(prior, sigma));
  }

  template <typename T>
  bool operator()(const T* center, T* residual) const {
    for (int i = 0; i < 3; ++i) residual[i] = (center[i] - prior_[i]) * inverse_sigma_[i];
    return true;
  }

 private:
  Eigen::Vector3d prior_;
  Eigen::Vector3d inverse_sigma_;
};

// The upright prior in sigmas: the z component of the camera's x axis in
// the world (R^T (1, 0, 0) for R = cam_from_world), the sine of its angle off
// the horizontal, over sin(sigma).
class UprightCost {
 public:
  explicit UprightCost(double sine_sigma) : inverse_sine_sigma_(1.0 / sine_sigma) {}

  static ceres::CostFunction* Create(double sine_sigma) {
    return new ceres::AutoDiffCostFunction<UprightCost, 1, 4>(new UprightCost(sine_sigma));
  }

  template <typename T>
  bool operator()(const T* rotation, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> cam_from_world(rotation);
    const Vector3<T> x_in_world = cam_from_world.conjugate() * Vector3<T>(T(1.0), T(0.0), T(0.0));
    residual[0] = x_in_world.z() * T(inverse_sine_sigma_);
    return true;
  }

 private:
  double inverse_sine_sigma_;
};

// The adjustment's own copy of the parameters, in a world shifted by
// `origin` (the anchor image's centre): centres and points are stored as
// offsets from it, so the scale image's centre is its offset from the anchor
// and keeps its norm on a sphere manifold.
struct ImageBlock {
  bool in_problem = false;
  bool variable = false;
  bool anchored = false;  // a variable image held fixed for the gauge
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
};

struct IntrinsicsBlock {
  double focal = 0.0;
  double aspect = 1.0;  // fy / fx
  Eigen::Vector2d principal_point = Eigen::Vector2d::Zero();
  Coefficients k{};
  int num_coefficients = 0;       // written back (4 where the camera had none)
  int num_free_coefficients = 0;  // the first ones are refined, the rest held
};

struct Observation {
  size_t point = 0;  // index into AdjustmentData::points
  int image = 0;
  Eigen::Vector2d pixel;
};

struct AdjustmentData {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  std::vector<ImageBlock> images;                           // one per reconstruction image
  std::vector<std::pair<int64_t, Eigen::Vector3d>> points;  // id, offset from origin
  std::vector<Observation> observations;
  std::vector<int> variable;  // images in the problem with a free pose, ascending
  std::vector<int> fixed;     // images in the problem held fixed, ascending
};

// Variable images as given (sorted, unique) or every registered image.
std::vector<int> VariableImages(const Reconstruction& reconstruction,
                                const std::vector<int>& requested) {
  std::vector<int> variable;
  if (requested.empty()) {
    for (size_t i = 0; i < reconstruction.images.size(); ++i) {
      if (reconstruction.images[i].registered) variable.push_back(static_cast<int>(i));
    }
    return variable;
  }
  for (const int image : requested) {
    if (image < 0 || static_cast<size_t>(image) >= reconstruction.images.size() ||
        !reconstruction.images[static_cast<size_t>(image)].registered) {
      throw std::invalid_argument("BundleAdjust: variable image " + std::to_string(image) +
                                  " is not a registered image");
    }
    variable.push_back(image);
  }
  std::sort(variable.begin(), variable.end());
  variable.erase(std::unique(variable.begin(), variable.end()), variable.end());
  return variable;
}

// The points to adjust: every point (global) or those the variable images see.
std::set<int64_t> PointsToAdjust(const Reconstruction& reconstruction,
                                 const std::vector<int>& variable, bool global) {
  std::set<int64_t> ids;
  if (global) {
    for (const auto& [id, point] : reconstruction.points) ids.insert(id);
    return ids;
  }
  for (const int image : variable) {
    for (const int64_t id : reconstruction.images[static_cast<size_t>(image)].point_of_keypoint) {
      if (id != kNoPoint) ids.insert(id);
    }
  }
  return ids;
}

// The observations of the adjusted points in registered images where the point
// starts in front of the camera; points with fewer than two such observations
// are left out (their depth would be free).
void CollectObservations(const Reconstruction& reconstruction, const std::vector<int>& variable,
                         bool global, AdjustmentData* data) {
  std::vector<char> is_variable(reconstruction.images.size(), 0);
  for (const int image : variable) is_variable[static_cast<size_t>(image)] = 1;
  data->images.assign(reconstruction.images.size(), ImageBlock{});
  for (const int64_t id : PointsToAdjust(reconstruction, variable, global)) {
    const ReconstructionPoint& point = reconstruction.points.at(id);
    std::vector<Observation> observations;
    for (const ImageObservation& o : point.track) {
      const ReconstructionImage& image = reconstruction.images[static_cast<size_t>(o.image)];
      if (!image.registered || !((image.cam_from_world * point.position).z() > 0.0)) continue;
      observations.push_back({data->points.size(), o.image, reconstruction.Pixel(o)});
    }
    if (observations.size() < 2) continue;
    data->points.emplace_back(id, point.position);
    for (const Observation& o : observations) {
      data->observations.push_back(o);
      ImageBlock& block = data->images[static_cast<size_t>(o.image)];
      block.in_problem = true;
      block.variable = is_variable[static_cast<size_t>(o.image)] != 0;
    }
  }
  for (size_t i = 0; i < data->images.size(); ++i) {
    if (!data->images[i].in_problem) continue;
    (data->images[i].variable ? data->variable : data->fixed).push_back(static_cast<int>(i));
  }
}

// The image whose centre becomes the origin: a fixed one if any (it anchors
// the gauge), else the first variable one.
int AnchorImage(const AdjustmentData& data) {
  return data.fixed.empty() ? data.variable.front() : data.fixed.front();
}

// Poses and points into the shifted frame of `data`.
void LoadParameters(const Reconstruction& reconstruction, AdjustmentData* data) {
  data->origin = CameraCenterInWorld(
      reconstruction.images[static_cast<size_t>(AnchorImage(*data))].cam_from_world);
  for (size_t i = 0; i < data->images.size(); ++i) {
    ImageBlock& block = data->images[i];
    if (!block.in_problem) continue;
    const Rigid3d& pose = reconstruction.images[i].cam_from_world;
    block.rotation = pose.rotation.normalized();
    block.center = CameraCenterInWorld(pose) - data->origin;
  }
  for (auto& [id, position] : data->points) position -= data->origin;
}

IntrinsicsBlock LoadIntrinsics(const Camera& camera, const BundleAdjustmentOptions& options) {
  IntrinsicsBlock intrinsics;
  intrinsics.focal = camera.fx;
  intrinsics.aspect = camera.fy / camera.fx;
  intrinsics.principal_point = {camera.cx, camera.cy};
  std::copy_n(camera.distortion.begin(),
              std::min(camera.distortion.size(), static_cast<size_t>(kNumCoefficients)),
              intrinsics.k.begin());
  intrinsics.num_coefficients = static_cast<int>(camera.distortion.size());
  if (!options.refine_distortion) return intrinsics;
  intrinsics.num_free_coefficients = intrinsics.num_coefficients;
  if (intrinsics.num_coefficients == 0) {  // k1 k2 p1 p2, of which k1 and k2 are refined
    intrinsics.num_coefficients = 4;
    intrinsics.num_free_coefficients = 2;
  }
  return intrinsics;
}

bool RefinesIntrinsics(const Reconstruction& reconstruction,
                       const BundleAdjustmentOptions& options) {
  return reconstruction.refine_camera &&
         (options.refine_focal || options.refine_principal_point || options.refine_distortion);
}

ceres::LossFunction* ReprojectionLoss(const BundleAdjustmentOptions& options) {
  if (options.loss == RobustLoss::kCauchy) return new ceres::CauchyLoss(options.loss_scale_px);
  return new ceres::HuberLoss(options.loss_scale_px);
}

// The image blocks and reprojection residuals; the residual block ids.
std::vector<ceres::ResidualBlockId> AddReprojections(const Reconstruction& reconstruction,
                                                     const BundleAdjustmentOptions& options,
                                                     AdjustmentData* data,
                                                     IntrinsicsBlock* intrinsics,
                                                     ceres::Problem* problem) {
  const bool refine = RefinesIntrinsics(reconstruction, options);
  ceres::LossFunction* loss = ReprojectionLoss(options);  // shared; the problem owns it
  std::vector<ceres::ResidualBlockId> ids;
  ids.reserve(data->observations.size());
  for (const Observation& o : data->observations) {
    ImageBlock& image = data->images[static_cast<size_t>(o.image)];
    double* point = data->points[o.point].second.data();
    if (refine) {
      ids.push_back(problem->AddResidualBlock(
          RefinedCameraCost::Create(intrinsics->aspect, o.pixel), loss,
          image.rotation.coeffs().data(), image.center.data(), point, &intrinsics->focal,
          intrinsics->principal_point.data(), intrinsics->k.data()));
    } else {
      ids.push_back(
          problem->AddResidualBlock(FixedCameraCost::Create(reconstruction.camera, o.pixel), loss,
                                    image.rotation.coeffs().data(), image.center.data(), point));
    }
  }
  for (ImageBlock& image : data->images) {
    if (!image.in_problem) continue;
    double* rotation = image.rotation.coeffs().data();
    double* center = image.center.data();
    if (image.variable) {
      problem->SetManifold(rotation, new ceres::EigenQuaternionManifold);
    } else {
      problem->SetParameterBlockConstant(rotation);
      problem->SetParameterBlockConstant(center);
    }
  }
  return ids;
}

// Focal, principal point and distortion free or held as the options say; the
// distortion coefficients the camera lacks stay zero (a subset manifold).
void ConfigureIntrinsics(const BundleAdjustmentOptions& options, IntrinsicsBlock* intrinsics,
                         ceres::Problem* problem) {
  if (!options.refine_focal) problem->SetParameterBlockConstant(&intrinsics->focal);
  if (!options.refine_principal_point) {
    problem->SetParameterBlockConstant(intrinsics->principal_point.data());
  }
  const int free_coefficients = intrinsics->num_free_coefficients;
  if (free_coefficients == 0) {
    problem->SetParameterBlockConstant(intrinsics->k.data());
    return;
  }
  std::vector<int> held;
  for (int i = 0; i < kNumCoefficients; ++i) {
    if (i >= free_coefficients) held.push_back(i);
  }
  if (!held.empty()) {
    problem->SetManifold(intrinsics->k.data(), new ceres::SubsetManifold(kNumCoefficients, held));
  }
}

// Whether a variable image has a usable prior; throws on a malformed one.
bool HasPrior(const ReconstructionImage& image, int index) {
  if (!image.prior_center) return false;
  const bool valid =
      image.prior_center->allFinite() && std::isfinite(image.prior_sigma_horizontal_m) &&
      image.prior_sigma_horizontal_m > 0.0 && std::isfinite(image.prior_sigma_vertical_m) &&
      image.prior_sigma_vertical_m > 0.0;
  if (!valid) {
    throw std::invalid_argument("BundleAdjust: image " + std::to_string(index) +
                                " has a prior centre that is not finite or whose sigmas are not "
                                "positive");
  }
  return true;
}

// Centre priors of the variable images; their centres (in the shifted frame).
std::vector<Eigen::Vector3d> AddPriors(const Reconstruction& reconstruction,
                                       const BundleAdjustmentOptions& options, AdjustmentData* data,
                                       ceres::Problem* problem) {
  std::vector<Eigen::Vector3d> centres;
  if (!options.use_priors) return centres;
  ceres::LossFunction* loss = new ceres::HuberLoss(options.prior_loss_sigmas);
  for (const int index : data->variable) {
    const ReconstructionImage& image = reconstruction.images[static_cast<size_t>(index)];
    if (!HasPrior(image, index)) continue;
    const Eigen::Vector3d sigma(image.prior_sigma_horizontal_m, image.prior_sigma_horizontal_m,
                                image.prior_sigma_vertical_m);
    centres.emplace_back(*image.prior_center - data->origin);
    problem->AddResidualBlock(CenterPriorCost::Create(centres.back(), sigma), loss,
                              data->images[static_cast<size_t>(index)].center.data());
  }
  if (centres.empty()) delete loss;
  return centres;
}

// Upright priors on the variable images (with the centre priors, when on);
// the cameras' x axes in the world at the start.
std::vector<Eigen::Vector3d> AddUprightPriors(const BundleAdjustmentOptions& options,
                                              AdjustmentData* data, ceres::Problem* problem) {
  std::vector<Eigen::Vector3d> x_axes;
  if (!options.use_priors || options.upright_sigma_deg == 0.0) return x_axes;
  ceres::LossFunction* loss = new ceres::HuberLoss(options.prior_loss_sigmas);
  const double sine_sigma = std::sin(options.upright_sigma_deg * kPi / 180.0);
  for (const int index : data->variable) {
    ImageBlock& block = data->images[static_cast<size_t>(index)];
    x_axes.push_back(block.rotation.conjugate() * Eigen::Vector3d::UnitX());
    problem->AddResidualBlock(UprightCost::Create(sine_sigma), loss,
                              block.rotation.coeffs().data());
  }
  if (x_axes.empty()) delete loss;
  return x_axes;
}

// Whether priors on >= 3 images leave the roll about their line free: their
// centres near one line (kStraightPriorRatio) and no upright prior across it
// (a vertical line: the roll is a heading, which no upright prior holds).
bool PriorsLeaveRollFree(const std::vector<Eigen::Vector3d>& prior_centres,
                         const std::vector<Eigen::Vector3d>& x_axes) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& c : prior_centres)
    mean += c / static_cast<double>(prior_centres.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& c : prior_centres) scatter += (c - mean) * (c - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
  const Eigen::Vector3d& values = eigen.eigenvalues();  // squared spreads, increasing
  if (values(1) >= kStraightPriorRatio * kStraightPriorRatio * values(2)) return false;
  const Eigen::Vector3d across = Eigen::Vector3d::UnitZ().cross(eigen.eigenvectors().col(2));
  if (x_axes.empty() || !(across.norm() > 1e-3)) return true;
  double leverage = 0.0;
  for (const Eigen::Vector3d& x : x_axes) {
    leverage += std::pow(x.dot(across.normalized()), 2) / static_cast<double>(x_axes.size());
  }
  return leverage < kMinUprightLeverage;
}

// Fixes what neither fixed images nor priors fix (see the header). Two fixed
// images observing the points fix all 7 degrees of freedom; one fixes all but
// the scale about its centre; none leaves all 7, and then the anchor (the first
// variable image) is held. The scale is held by keeping the next variable
// image's centre on the sphere about the anchor's centre (the origin) through
// its current position. Priors on >= 3 variable images fix the whole gauge
// but the roll about a line they lie near, which the upright prior holds or
// else the anchor's rotation (`roll_free`); on >= 1 they fix the scale left
// by a single fixed image. True when only the anchor's rotation was held.
bool FixGauge(int num_priors, bool roll_free, AdjustmentData* data, ceres::Problem* problem) {
  const size_t num_fixed = data->fixed.size();
  const int anchor = AnchorImage(*data);
  if (num_fixed == 0 && num_priors >= 3) {
    if (!roll_free) return false;
    problem->SetParameterBlockConstant(
        data->images[static_cast<size_t>(anchor)].rotation.coeffs().data());
    return true;
  }
  if (num_fixed >= 2 || (num_fixed == 1 && num_priors >= 1)) return false;
  if (num_fixed == 0) {
    ImageBlock& block = data->images[static_cast<size_t>(anchor)];
    block.anchored = true;
    problem->SetParameterBlockConstant(block.rotation.coeffs().data());
    problem->SetParameterBlockConstant(block.center.data());
  }
  double farthest = 0.0;
  for (const int image : data->variable) {
    farthest = std::max(farthest, data->images[static_cast<size_t>(image)].center.norm());
  }
  for (const int image : data->variable) {
    ImageBlock& block = data->images[static_cast<size_t>(image)];
    if (image == anchor || !(block.center.norm() > kCoincidentCentreFraction * farthest)) continue;
    problem->SetManifold(block.center.data(), new ceres::SphereManifold<3>);
    return false;
  }
  // Every centre coincides with the anchor's (pure rotation): no scale to hold.
  return false;
}

// Points first in the Schur elimination, then poses and intrinsics.
void SetOrdering(const AdjustmentData& data, ceres::Problem* problem,
                 ceres::Solver::Options* solver_options) {
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  std::vector<double*> blocks;
  problem->GetParameterBlocks(&blocks);
  std::set<const double*> points;
  for (const auto& [id, position] : data.points) points.insert(position.data());
  for (double* block : blocks) ordering->AddElementToGroup(block, points.count(block) ? 0 : 1);
  solver_options->linear_solver_ordering = ordering;
}

ceres::Solver::Options SolverOptions(const BundleAdjustmentOptions& options, size_t num_variable) {
  // COLMAP's choice: dense Schur for a few images, sparse beyond.
  constexpr size_t kMaxDenseImages = 50;
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_SCHUR;
  if (num_variable > kMaxDenseImages) {
    solver_options.linear_solver_type = ceres::IsSparseLinearAlgebraLibraryTypeAvailable(
                                            solver_options.sparse_linear_algebra_library_type)
                                            ? ceres::SPARSE_SCHUR
                                            : ceres::ITERATIVE_SCHUR;
    if (solver_options.linear_solver_type == ceres::ITERATIVE_SCHUR) {
      solver_options.preconditioner_type = ceres::SCHUR_JACOBI;
    }
  }
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.num_threads = options.num_threads;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  return solver_options;
}

// Unrobustified RMS of the reprojection residuals (pixels).
double RmsError(ceres::Problem* problem, const std::vector<ceres::ResidualBlockId>& ids) {
  ceres::Problem::EvaluateOptions evaluate;
  evaluate.residual_blocks = ids;
  evaluate.apply_loss_function = false;
  double cost = 0.0;
  if (!problem->Evaluate(evaluate, &cost, nullptr, nullptr, nullptr)) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return std::sqrt(2.0 * cost / static_cast<double>(ids.size()));
}

void StoreResults(const AdjustmentData& data, const IntrinsicsBlock& intrinsics,
                  bool refined_intrinsics, Reconstruction* reconstruction) {
  for (const int index : data.variable) {
    const ImageBlock& block = data.images[static_cast<size_t>(index)];
    if (block.anchored) continue;  // exactly as it was
    const Eigen::Quaterniond rotation = block.rotation.normalized();
    reconstruction->images[static_cast<size_t>(index)].cam_from_world =
        Rigid3d(rotation, -(rotation * (block.center + data.origin)));
  }
  for (const auto& [id, position] : data.points) {
    reconstruction->points.at(id).position = position + data.origin;
  }
  if (!refined_intrinsics) return;
  Camera& camera = reconstruction->camera;
  camera.fx = intrinsics.focal;
  camera.fy = intrinsics.focal * intrinsics.aspect;
  camera.cx = intrinsics.principal_point.x();
  camera.cy = intrinsics.principal_point.y();
  camera.distortion.assign(intrinsics.k.begin(),
                           intrinsics.k.begin() + intrinsics.num_coefficients);
}

bool AllFinite(const AdjustmentData& data, const IntrinsicsBlock& intrinsics) {
  for (const ImageBlock& block : data.images) {
    if (!block.rotation.coeffs().allFinite() || !block.center.allFinite()) return false;
  }
  for (const auto& [id, position] : data.points) {
    if (!position.allFinite()) return false;
  }
  return std::isfinite(intrinsics.focal) && intrinsics.principal_point.allFinite() &&
         std::all_of(intrinsics.k.begin(), intrinsics.k.end(),
                     [](double k) { return std::isfinite(k); });
}

// Each adjusted point's mean reprojection error over its registered images.
void UpdatePointErrors(const AdjustmentData& data, Reconstruction* reconstruction) {
  for (const auto& [id, position] : data.points) {
    ReconstructionPoint& point = reconstruction->points.at(id);
    double sum = 0.0;
    int count = 0;
    for (const ImageObservation& o : point.track) {
      if (!reconstruction->images[static_cast<size_t>(o.image)].registered) continue;
      sum += reconstruction->ReprojectionError(point, o);
      ++count;
    }
    point.mean_error_px = sum / count;  // at least two observations: it was adjusted
  }
}

}  // namespace

void BundleAdjustmentOptions::Check() const {
  CheckOption(loss == RobustLoss::kHuber || loss == RobustLoss::kCauchy,
              "BundleAdjustmentOptions.loss is not a known loss");
  CheckOption(std::isfinite(loss_scale_px) && loss_scale_px > 0.0,
              "BundleAdjustmentOptions.loss_scale_px must be positive, got " +
                  std::to_string(loss_scale_px));
  CheckOption(std::isfinite(prior_loss_sigmas) && prior_loss_sigmas > 0.0,
              "BundleAdjustmentOptions.prior_loss_sigmas must be positive, got " +
                  std::to_string(prior_loss_sigmas));
  CheckOption(
      std::isfinite(upright_sigma_deg) && upright_sigma_deg >= 0.0 && upright_sigma_deg < 90.0,
      "BundleAdjustmentOptions.upright_sigma_deg must be in [0, 90), got " +
          std::to_string(upright_sigma_deg));
  CheckOption(max_iterations >= 1, "BundleAdjustmentOptions.max_iterations must be >= 1, got " +
                                       std::to_string(max_iterations));
  CheckOption(std::isfinite(function_tolerance) && function_tolerance >= 0.0,
              "BundleAdjustmentOptions.function_tolerance must be >= 0, got " +
                  std::to_string(function_tolerance));
  CheckOption(num_threads >= 1, "BundleAdjustmentOptions.num_threads must be >= 1, got " +
                                    std::to_string(num_threads));
}

BundleAdjustmentSummary BundleAdjust(Reconstruction* reconstruction,
                                     const std::vector<int>& variable_images,
                                     const BundleAdjustmentOptions& options) {
  options.Check();
  const std::vector<int> variable = VariableImages(*reconstruction, variable_images);
  AdjustmentData data;
  CollectObservations(*reconstruction, variable, variable_images.empty(), &data);
  BundleAdjustmentSummary result;
  if (data.variable.empty()) {
    result.message = "nothing to adjust: no variable image observes a point seen twice";
    return result;
  }
  LoadParameters(*reconstruction, &data);
  const bool refine = RefinesIntrinsics(*reconstruction, options);
  IntrinsicsBlock intrinsics = LoadIntrinsics(reconstruction->camera, options);

  ceres::Problem problem;
  const std::vector<ceres::ResidualBlockId> reprojections =
      AddReprojections(*reconstruction, options, &data, &intrinsics, &problem);
  if (refine) ConfigureIntrinsics(options, &intrinsics, &problem);
  const std::vector<Eigen::Vector3d> prior_centres =
      AddPriors(*reconstruction, options, &data, &problem);
  const std::vector<Eigen::Vector3d> x_axes = AddUprightPriors(options, &data, &problem);
  const int num_priors = static_cast<int>(prior_centres.size());
  result.upright_residuals = static_cast<int>(x_axes.size());
  result.rotation_held = FixGauge(
      num_priors, num_priors >= 3 && PriorsLeaveRollFree(prior_centres, x_axes), &data, &problem);
  ceres::Solver::Options solver_options = SolverOptions(options, data.variable.size());
  SetOrdering(data, &problem, &solver_options);

  result.residuals = static_cast<int>(reprojections.size());
  result.initial_rms_px = RmsError(&problem, reprojections);
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  result.message = summary.message;
  result.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  result.success = summary.IsSolutionUsable() && AllFinite(data, intrinsics);
  if (result.success) {
    result.final_rms_px = RmsError(&problem, reprojections);
    StoreResults(data, intrinsics, refine, reconstruction);
  } else {
    result.final_rms_px = result.initial_rms_px;
  }
  UpdatePointErrors(data, reconstruction);
  return result;
}

}  // namespace bimodal
