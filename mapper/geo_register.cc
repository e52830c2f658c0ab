#include "mapper/geo_register.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "shared/estimators/ransac.h"
#include "shared/estimators/sim3_ransac.h"
#include "shared/geometry/sim3.h"
#include "shared/util/error.h"
#include "shared/util/numbers.h"

namespace bimodal {
namespace {

// RANSAC's seed: fixed, so the same reconstruction and geotags always give
// the same registration.
constexpr uint64_t kRansacSeed = 0x6765'6f72'6567'6973ULL;  // "georegis"
// The mean of the cameras' unit down vectors must be at least this long for
// the up prior to mean anything (cameras that agree roughly on "down").
constexpr double kMinDownCoherence = 0.3;
// Levelling needs the smallest eigenvalue of the x axes' scatter well apart
// from the second (else the vertical is no clear direction): at most this
// fraction of it.
constexpr double kMaxLevelEigenRatio = 0.25;
// The horizontal spread (m^2, summed) the inliers need for the heading refit
// after levelling, relative to their 3D spread.
constexpr double kMinHorizontalSpread = 1e-6;
constexpr double kPi = 3.14159265358979323846;

double Degrees(double radians) { return radians * 180.0 / kPi; }

// For figures in reasons.
double Round2(double value) { return std::round(100.0 * value) / 100.0; }

// The straight-line model for collinear world centres: the camera at
// coordinate lambda along the world line is at enu = offset + lambda *
// direction (direction = scale * R * world axis). Linear in (offset,
// direction); two centres determine it.
struct LineModel {
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();
};

class LineEstimator {
 public:
  using Model = LineModel;
  static constexpr int kMinSampleSize = 2;
  static constexpr int kMaxModels = 1;

  LineEstimator(const std::vector<double>& lambdas, const std::vector<Eigen::Vector3d>& in_enu)
      : lambdas_(lambdas), in_enu_(in_enu) {}

  int Estimate(const std::array<size_t, kMinSampleSize>& sample,
               std::array<Model, kMaxModels>* models) const {
    const double span = lambdas_[sample[1]] - lambdas_[sample[0]];
    if (!(std::abs(span) > 0.0)) return 0;
    LineModel& model = (*models)[0];
    model.direction = (in_enu_[sample[1]] - in_enu_[sample[0]]) / span;
    model.offset = in_enu_[sample[0]] - lambdas_[sample[0]] * model.direction;
    return model.direction.allFinite() ? 1 : 0;
  }

  double SquaredResidual(const Model& model, size_t i) const {
    return (model.offset + lambdas_[i] * model.direction - in_enu_[i]).squaredNorm();
  }

  // Least squares per ENU axis: a straight-line regression on lambda.
  bool Refine(const std::vector<size_t>& inliers, Model* model) const {
    if (inliers.size() < 2) return false;
    double mean_lambda = 0.0;
    Eigen::Vector3d mean_enu = Eigen::Vector3d::Zero();
    for (const size_t i : inliers) {
      mean_lambda += lambdas_[i];
      mean_enu += in_enu_[i];
    }
    mean_lambda /= static_cast<double>(inliers.size());
    mean_enu /= static_cast<double>(inliers.size());
    double sxx = 0.0;
    Eigen::Vector3d sxy = Eigen::Vector3d::Zero();
    for (const size_t i : inliers) {
      const double dl = lambdas_[i] - mean_lambda;
      sxx += dl * dl;
      sxy += dl * (in_enu_[i] - mean_enu);
    }
    if (!(sxx > 0.0)) return false;
    model->direction = sxy / sxx;
    model->offset = mean_enu - mean_lambda * model->direction;
    return true;
  }

 private:
  const std::vector<double>& lambdas_;
  const std::vector<Eigen::Vector3d>& in_enu_;
};

// A robust similarity for collinear world centres: scale and the track's
// direction from the line model; the roll about the track is arbitrary (the
// smallest rotation taking the world line onto the ENU one) and must come
// from the up prior.
Sim3RansacResult EstimateLineSim3(const std::vector<Eigen::Vector3d>& in_world,
                                  const std::vector<Eigen::Vector3d>& in_enu,
                                  const PrincipalAxes& world_axes,
                                  const Sim3RansacOptions& options) {
  std::vector<double> lambdas;
  lambdas.reserve(in_world.size());
  for (const Eigen::Vector3d& c : in_world) {
    lambdas.push_back(world_axes.axis.dot(c - world_axes.centroid));
  }
  const LineEstimator estimator(lambdas, in_enu);
  const RansacReport<LineModel> report = Ransac(options.ransac, estimator, in_world.size());
  Sim3RansacResult result;
  result.num_trials = report.num_trials;
  result.inlier_mask = report.inlier_mask;
  result.num_inliers = report.num_inliers;
  const size_t min_inliers = static_cast<size_t>(options.min_num_inliers);
  LineModel model = report.model;
  std::vector<size_t> inliers;
  for (size_t i = 0; i < report.inlier_mask.size(); ++i) {
    if (report.inlier_mask[i]) inliers.push_back(i);
  }
  if (!report.success || inliers.size() < min_inliers || !estimator.Refine(inliers, &model) ||
      !(model.direction.norm() > 0.0)) {
    result.reason = "no consensus on the straight track: the best line has " +
                    std::to_string(report.num_inliers) + " inliers (at least " +
                    std::to_string(min_inliers) + " needed)";
    return result;
  }
  Sim3d& enu_from_world = result.b_from_a;
  enu_from_world.scale = model.direction.norm();
  enu_from_world.rotation = Eigen::Quaterniond::FromTwoVectors(world_axes.axis, model.direction);
  // offset = enu of lambda 0 = the image of the world centroid.
  enu_from_world.translation =
      model.offset - enu_from_world.scale * (enu_from_world.rotation * world_axes.centroid);
  double sum_squares = 0.0;
  for (const size_t i : inliers) {
    sum_squares += (enu_from_world * in_world[i] - in_enu[i]).squaredNorm();
  }
  result.rms_error = std::sqrt(sum_squares / static_cast<double>(inliers.size()));
  result.success = true;
  return result;
}

// The up-vector prior: the angle of the rotation about `axis` that turns
// `down` (the cameras' mean down vector in ENU) closest to -z. With Rodrigues,
// -z . R(theta) down = A cos(theta) + B sin(theta) + const, where A is the
// dot product of the parts of -z and `down` across the axis and B = -z .
// (axis x down); its maximum is at atan2(B, A). Nullopt when no rotation
// about this axis moves `down` towards -z (a vertical axis, or cameras
// whose down is along the track).
std::optional<double> UpPriorAngle(const Eigen::Vector3d& axis, const Eigen::Vector3d& down) {
  const Eigen::Vector3d minus_z = -Eigen::Vector3d::UnitZ();
  const double a = minus_z.dot(down) - axis.dot(down) * axis.dot(minus_z);
  const double b = minus_z.dot(axis.cross(down));
  if (!(std::hypot(a, b) > 1e-6 * down.norm())) return std::nullopt;
  return std::atan2(b, a);
}

// The mean of the registered cameras' down vectors (+y of the camera) in ENU
// under `enu_from_world`; its length says how well they agree.
Eigen::Vector3d MeanDownInEnu(const Reconstruction& reconstruction, const Sim3d& enu_from_world) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int count = 0;
  for (const ReconstructionImage& image : reconstruction.images) {
    if (!image.registered) continue;
    const Eigen::Quaterniond enu_from_cam =
        enu_from_world.rotation * image.cam_from_world.rotation.inverse();
    sum += enu_from_cam * Eigen::Vector3d::UnitY();
    ++count;
  }
  return count > 0 ? Eigen::Vector3d(sum / count) : Eigen::Vector3d::Zero();
}

// `enu_from_world` followed by the rotation by `angle` about the line through
// `pivot` along `axis` (unit), both in ENU.
Sim3d RotateAboutLine(const Sim3d& enu_from_world, const Eigen::Vector3d& axis,
                      const Eigen::Vector3d& pivot, double angle) {
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(angle, axis));
  Sim3d result = enu_from_world;
  result.rotation = (turn * enu_from_world.rotation).normalized();
  result.translation = turn * (enu_from_world.translation - pivot) + pivot;
  return result;
}

// The map's up direction in the world under `enu_from_world`.
Eigen::Vector3d UpInWorld(const Sim3d& enu_from_world) {
  return enu_from_world.rotation.inverse() * Eigen::Vector3d::UnitZ();
}

// Levelling's vertical in ENU under `enu_from_world` (see the options): the
// direction most orthogonal to the registered cameras' x axes, pointing
// against their mean down vector. Nullopt when the x axes do not span a
// plane, the cameras are not upright, or their down vectors do not tell up
// from down.
std::optional<Eigen::Vector3d> LevelledVertical(const Reconstruction& reconstruction,
                                                const Sim3d& enu_from_world,
                                                const GeoRegisterOptions& options) {
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  int count = 0;
  for (const ReconstructionImage& image : reconstruction.images) {
    if (!image.registered) continue;
    const Eigen::Vector3d x = enu_from_world.rotation *
                              (image.cam_from_world.rotation.inverse() * Eigen::Vector3d::UnitX());
    scatter += x * x.transpose();
    ++count;
  }
  if (count < 3) return std::nullopt;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter / count);
  const Eigen::Vector3d& values = eigen.eigenvalues();  // increasing
  const double max_roll = std::sin(options.level_max_roll_deg * kPi / 180.0);
  if (!(values(1) >= options.level_min_spread) || values(0) > kMaxLevelEigenRatio * values(1) ||
      values(0) > max_roll * max_roll) {
    return std::nullopt;
  }
  const Eigen::Vector3d vertical = eigen.eigenvectors().col(0).normalized();
  const double along_down = vertical.dot(MeanDownInEnu(reconstruction, enu_from_world));
  if (!(std::abs(along_down) >= kMinDownCoherence)) return std::nullopt;
  return along_down < 0.0 ? vertical : Eigen::Vector3d(-vertical);
}

// `enu_from_world` levelled: turned by the smallest rotation taking
// `vertical` (in ENU) to +z, then heading, scale and translation refitted to
// the inliers' geotags with the vertical held (OpenSfM's orientation-prior
// alignment): the least-squares 2D similarity of the horizontal positions
// and the mean height offset. Nullopt when the inliers have no horizontal
// spread to fit the heading to.
std::optional<Sim3d> Level(const Sim3d& enu_from_world, const Eigen::Vector3d& vertical,
                           const std::vector<Eigen::Vector3d>& in_world,
                           const std::vector<Eigen::Vector3d>& in_enu,
                           const std::vector<char>& inlier_mask) {
  const Eigen::Quaterniond level =
      Eigen::Quaterniond::FromTwoVectors(vertical, Eigen::Vector3d::UnitZ());
  Sim3d levelled = enu_from_world;
  levelled.rotation = (level * enu_from_world.rotation).normalized();
  levelled.translation = level * enu_from_world.translation;  // refitted below
  std::vector<Eigen::Vector3d> from;
  std::vector<Eigen::Vector3d> to;
  for (size_t k = 0; k < in_world.size(); ++k) {
    if (!inlier_mask[k]) continue;
    from.push_back(levelled * in_world[k]);
    to.push_back(in_enu[k]);
  }
  Eigen::Vector3d mean_from = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_to = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < from.size(); ++k) {
    mean_from += from[k] / static_cast<double>(from.size());
    mean_to += to[k] / static_cast<double>(from.size());
  }
  // With p, q the centred horizontal positions: q ~ (a + ib) p as complex
  // numbers, a = sum p.q / sum |p|^2, b = sum p x q / sum |p|^2.
  double spread = 0.0, spread_3d = 0.0, a = 0.0, b = 0.0;
  for (size_t k = 0; k < from.size(); ++k) {
    const Eigen::Vector2d p = (from[k] - mean_from).head<2>();
    const Eigen::Vector2d q = (to[k] - mean_to).head<2>();
    spread += p.squaredNorm();
    spread_3d += (from[k] - mean_from).squaredNorm();
    a += p.dot(q);
    b += p.x() * q.y() - p.y() * q.x();
  }
  if (!(spread > kMinHorizontalSpread * spread_3d) || !(std::hypot(a, b) > 0.0)) {
    return std::nullopt;
  }
  const double scale = std::hypot(a, b) / spread;
  const Eigen::Quaterniond heading(Eigen::AngleAxisd(std::atan2(b, a), Eigen::Vector3d::UnitZ()));
  // enu = scale * heading * levelled(world) + shift.
  const Eigen::Vector3d shift = mean_to - scale * (heading * mean_from);
  Sim3d result;
  result.scale = scale * levelled.scale;
  result.rotation = (heading * levelled.rotation).normalized();
  result.translation = scale * (heading * levelled.translation) + shift;
  if (!result.translation.allFinite() || !(result.scale > 0.0)) return std::nullopt;
  return result;
}

// The robust similarity enu_from_world of the centres to their geotags:
// Umeyama in RANSAC, or the line model when the centres are collinear
// (`*collinear` says which). Nullopt with `*reason` on failure.
std::optional<Sim3RansacResult> FitSimilarity(const std::vector<Eigen::Vector3d>& in_world,
                                              const std::vector<Eigen::Vector3d>& in_enu,
                                              const GeoRegisterOptions& options, bool* collinear,
                                              std::string* reason) {
  Sim3RansacOptions ransac;
  ransac.ransac.max_error = options.max_error_m;
  ransac.ransac.seed = kRansacSeed;
  ransac.min_num_inliers = options.min_geotags;
  const std::string figures = std::to_string(in_world.size()) + " geotagged images";
  const PrincipalAxes world_axes = ComputePrincipalAxes(in_world);
  if (!(world_axes.singular(0) > 0.0)) {
    *reason = "the " + figures + " share one camera centre in the reconstruction";
    return std::nullopt;
  }
  // Collinear world centres leave Umeyama's rotation undefined: the line
  // model below is fitted instead and the roll left to the up prior.
  *collinear = !SpreadOffLine(world_axes, kCollinearSpreadRatio);
  if (*collinear && !options.up_prior) {
    *reason = "the camera centres of the " + figures +
              " are collinear and the up prior is off: the roll about the track is unobservable";
    return std::nullopt;
  }
  Sim3RansacResult fit = *collinear ? EstimateLineSim3(in_world, in_enu, world_axes, ransac)
                                    : EstimateSim3Robust(in_world, in_enu, ransac);
  if (!fit.success) {
    *reason =
        figures + ", inlier distance " + FormatShortest(options.max_error_m) + " m: " + fit.reason;
    return std::nullopt;
  }
  return fit;
}

// The roll about the track on result->enu_from_world, when the options and
// the inliers' track (their centres as the similarity places them) call for
// it. False with a reason when the roll is unobservable and the prior cannot
// fix it (collinear centres); a near-straight track the prior cannot help
// keeps the similarity's own roll.
bool RollAboutTrack(const Reconstruction& reconstruction,
                    const std::vector<Eigen::Vector3d>& in_world,
                    const std::vector<char>& inlier_mask, bool collinear,
                    const GeoRegisterOptions& options, GeoRegisterResult* result) {
  std::vector<Eigen::Vector3d> inliers_in_enu;
  for (size_t k = 0; k < in_world.size(); ++k) {
    if (inlier_mask[k]) inliers_in_enu.push_back(result->enu_from_world * in_world[k]);
  }
  const PrincipalAxes track = ComputePrincipalAxes(inliers_in_enu);
  const bool straight = track.singular(1) < options.straight_ratio * track.singular(0);
  if (!(options.force_up_prior || collinear || straight)) return true;
  const Eigen::Vector3d down = MeanDownInEnu(reconstruction, result->enu_from_world);
  const std::optional<double> angle =
      down.norm() >= kMinDownCoherence ? UpPriorAngle(track.axis, down) : std::nullopt;
  if (angle) {
    result->enu_from_world =
        RotateAboutLine(result->enu_from_world, track.axis, track.centroid, *angle);
    result->up_prior_method = UpPriorMethod::kRollAboutTrack;
    return true;
  }
  if (!collinear) return true;
  result->reason =
      "the geotagged camera centres are collinear and the up prior cannot fix the "
      "roll: the cameras' mean down vector has length " +
      FormatShortest(Round2(down.norm())) + " (at least " + FormatShortest(kMinDownCoherence) +
      " needed) and the track's cosine with "
      "the vertical is " +
      FormatShortest(Round2(std::abs(track.axis.z())));
  return false;
}

// The up-vector prior on result->enu_from_world (see the options):
// levelling from the cameras where they allow it, else the roll about a
// straight track. False with a reason when collinear centres leave the roll
// unobservable and neither fixes it.
bool UpPrior(const Reconstruction& reconstruction, const std::vector<Eigen::Vector3d>& in_world,
             const std::vector<Eigen::Vector3d>& in_enu, const std::vector<char>& inlier_mask,
             bool collinear, const GeoRegisterOptions& options, GeoRegisterResult* result) {
  if (!options.up_prior) return true;  // collinear centres were refused already
  const Sim3d similarity = result->enu_from_world;
  const std::optional<Eigen::Vector3d> vertical =
      options.level_from_cameras ? LevelledVertical(reconstruction, similarity, options)
                                 : std::nullopt;
  const std::optional<Sim3d> levelled =
      vertical ? Level(similarity, *vertical, in_world, in_enu, inlier_mask) : std::nullopt;
  if (levelled) {
    result->enu_from_world = *levelled;
    result->up_prior_method = UpPriorMethod::kLevelFromCameras;
  } else if (!RollAboutTrack(reconstruction, in_world, inlier_mask, collinear, options, result)) {
    return false;
  }
  const double cosine = UpInWorld(similarity).dot(UpInWorld(result->enu_from_world));
  result->tilt_correction_deg = Degrees(std::acos(std::clamp(cosine, -1.0, 1.0)));
  return true;
}

// Moves the reconstruction into ENU and sets the geotag priors (cleared on
// images without a geotag: an old prior would be in the old frame).
void Apply(const Sim3d& enu_from_world, const std::vector<std::optional<Geotag>>& geotags,
           const EnuFrame& frame, const GeoRegisterOptions& options,
           Reconstruction* reconstruction) {
  for (size_t i = 0; i < reconstruction->images.size(); ++i) {
    ReconstructionImage& image = reconstruction->images[i];
    if (image.registered) image.cam_from_world = enu_from_world.TransformPose(image.cam_from_world);
    image.prior_center.reset();
    image.prior_sigma_horizontal_m = 0.0;
    image.prior_sigma_vertical_m = 0.0;
    if (!geotags[i]) continue;
    const double accuracy = geotags[i]->accuracy_m;
    const double sigma = accuracy > 0.0 ? accuracy : options.default_accuracy_m;
    image.prior_center = frame.ToEnu(geotags[i]->position);
    image.prior_sigma_horizontal_m = sigma;
    image.prior_sigma_vertical_m = options.vertical_factor * sigma;
  }
  for (auto& [id, point] : reconstruction->points) point.position = enu_from_world * point.position;
}

}  // namespace

const char* UpPriorMethodName(UpPriorMethod method) {
  switch (method) {
    case UpPriorMethod::kNone:
      return "none";
    case UpPriorMethod::kLevelFromCameras:
      return "level_from_cameras";
    case UpPriorMethod::kRollAboutTrack:
      return "roll_about_track";
  }
  return "unknown";
}

void GeoRegisterOptions::Check() const {
  if (origin) {
    try {
      CheckGeodetic(*origin, "GeoRegisterOptions.origin");
    } catch (const InputError& error) {
      throw ConfigError(error.what());
    }
  }
  CheckOption(std::isfinite(max_error_m) && max_error_m > 0.0,
              "GeoRegisterOptions.max_error_m must be positive and finite, got " +
                  std::to_string(max_error_m));
  CheckOption(min_geotags >= 3,
              "GeoRegisterOptions.min_geotags must be >= 3, got " + std::to_string(min_geotags));
  CheckOption(level_min_spread > 0.0 && level_min_spread <= 0.5,
              "GeoRegisterOptions.level_min_spread must be in (0, 0.5], got " +
                  std::to_string(level_min_spread));
  CheckOption(level_max_roll_deg > 0.0 && level_max_roll_deg < 90.0,
              "GeoRegisterOptions.level_max_roll_deg must be in (0, 90), got " +
                  std::to_string(level_max_roll_deg));
  CheckOption(
      straight_ratio > 0.0 && straight_ratio <= 1.0,
      "GeoRegisterOptions.straight_ratio must be in (0, 1], got " + std::to_string(straight_ratio));
  CheckOption(std::isfinite(default_accuracy_m) && default_accuracy_m > 0.0,
              "GeoRegisterOptions.default_accuracy_m must be positive and finite, got " +
                  std::to_string(default_accuracy_m));
  CheckOption(std::isfinite(vertical_factor) && vertical_factor > 0.0,
              "GeoRegisterOptions.vertical_factor must be positive and finite, got " +
                  std::to_string(vertical_factor));
}

GeoRegisterResult GeoRegister(Reconstruction* reconstruction,
                              const std::vector<std::optional<Geotag>>& geotags,
                              const GeoRegisterOptions& options) {
  options.Check();
  const std::vector<ReconstructionImage>& images = reconstruction->images;
  if (geotags.size() != images.size()) {
    throw std::invalid_argument("GeoRegister: " + std::to_string(geotags.size()) + " geotags for " +
                                std::to_string(images.size()) + " images");
  }
  GeoRegisterResult result;
  std::optional<Geodetic> origin = options.origin;
  std::vector<size_t> tagged;  // registered images with a geotag, in image order
  for (size_t i = 0; i < images.size(); ++i) {
    if (!geotags[i]) continue;
    CheckGeodetic(geotags[i]->position, "geotag of image '" + images[i].name + "'");
    if (!origin) origin = geotags[i]->position;
    if (images[i].registered) tagged.push_back(i);
  }
  if (origin) result.origin = *origin;
  result.geotags = static_cast<int>(tagged.size());
  if (result.geotags < options.min_geotags) {
    result.reason = std::to_string(result.geotags) + " registered images have geotags; " +
                    std::to_string(options.min_geotags) + " needed";
    return result;
  }
  const EnuFrame frame(result.origin);
  std::vector<Eigen::Vector3d> in_world;
  std::vector<Eigen::Vector3d> in_enu;
  for (const size_t i : tagged) {
    in_world.push_back(CameraCenterInWorld(images[i].cam_from_world));
    in_enu.push_back(frame.ToEnu(geotags[i]->position));
  }
  bool collinear = false;
  const std::optional<Sim3RansacResult> fit =
      FitSimilarity(in_world, in_enu, options, &collinear, &result.reason);
  if (!fit) return result;
  result.inliers = static_cast<int>(fit->num_inliers);
  result.enu_from_world = fit->b_from_a;
  if (!UpPrior(*reconstruction, in_world, in_enu, fit->inlier_mask, collinear, options, &result)) {
    return result;
  }

  double sum_squares = 0.0;
  for (size_t k = 0; k < in_world.size(); ++k) {
    const double error = (result.enu_from_world * in_world[k] - in_enu[k]).norm();
    result.residuals_m.push_back(error);
    if (fit->inlier_mask[k]) sum_squares += error * error;
  }
  result.rms_error_m = std::sqrt(sum_squares / static_cast<double>(result.inliers));
  Apply(result.enu_from_world, geotags, frame, options, reconstruction);
  result.success = true;
  return result;
}

}  // namespace bimodal
