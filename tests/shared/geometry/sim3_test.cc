#include "shared/geometry/sim3.h"

#include <cmath>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/helpers/eigen_matchers.h"
#include "tests/helpers/random.h"

namespace bimodal {
namespace {

using testing::EigenNear;
using testing::RotationNear;

Eigen::Quaterniond RandomRotation(Random& random) {
  return Eigen::Quaterniond(random.Normal(0, 1), random.Normal(0, 1), random.Normal(0, 1),
                            random.Normal(0, 1))
      .normalized();
}

std::vector<Eigen::Vector3d> RandomPoints(Random& random, int count, double extent) {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < count; ++i) {
    points.emplace_back(random.Uniform(-extent, extent), random.Uniform(-extent, extent),
                        random.Uniform(-extent, extent));
  }
  return points;
}

Sim3d RandomSim3(Random& random) {
  return {random.Uniform(0.1, 20.0), RandomRotation(random),
          Eigen::Vector3d(random.Uniform(-100, 100), random.Uniform(-100, 100),
                          random.Uniform(-100, 100))};
}

TEST(Sim3Test, RecoversKnownTransformExactly) {
  Random random = testing::TestRandom();
  for (int trial = 0; trial < 50; ++trial) {
    const Sim3d truth = RandomSim3(random);
    const auto points_a = RandomPoints(random, 3 + trial, 10.0);
    std::vector<Eigen::Vector3d> points_b;
    for (const auto& point : points_a) points_b.push_back(truth * point);
    const auto estimate = EstimateSim3(points_a, points_b);
    ASSERT_TRUE(estimate.has_value());
    EXPECT_NEAR(estimate->scale, truth.scale, 1e-9 * truth.scale);
    EXPECT_THAT(estimate->rotation, RotationNear(truth.rotation, 1e-9));
    EXPECT_THAT(estimate->translation, EigenNear(truth.translation, 1e-7));
  }
}

// With sigma = 1 cm of noise on the target points, the estimate's errors shrink
// like sigma / sqrt(n): for n = 400 points over +/-10 m, about 0.5 mm in
// translation and 5e-5 rad in rotation, i.e. about 1 mm at the farthest
// point; 5 mm bounds it with margin.
TEST(Sim3Test, WithinNoiseWithNoise) {
  Random random = testing::TestRandom();
  const double sigma_m = 0.01;
  for (int trial = 0; trial < 10; ++trial) {
    Sim3d truth = RandomSim3(random);
    truth.scale = random.Uniform(0.5, 2.0);
    const auto points_a = RandomPoints(random, 400, 10.0);
    std::vector<Eigen::Vector3d> points_b;
    for (const auto& point : points_a) {
      points_b.emplace_back(truth * point + Eigen::Vector3d(random.Normal(0, sigma_m),
                                                            random.Normal(0, sigma_m),
                                                            random.Normal(0, sigma_m)));
    }
    const auto estimate = EstimateSim3(points_a, points_b);
    ASSERT_TRUE(estimate.has_value());
    double worst_m = 0.0;
    for (const auto& point : points_a) {
      worst_m = std::max(worst_m, ((*estimate) * point - truth * point).norm());
    }
    EXPECT_LT(worst_m, 5e-3) << "trial " << trial;
    EXPECT_NEAR(estimate->scale, truth.scale, 1e-3 * truth.scale);
  }
}

TEST(Sim3Test, RigidRecoversKnownTransform) {
  Random random = testing::TestRandom();
  const Sim3d truth = RandomSim3(random);
  const auto points_a = RandomPoints(random, 10, 5.0);
  std::vector<Eigen::Vector3d> points_b;
  for (const auto& point : points_a)
    points_b.emplace_back(truth.rotation * point + truth.translation);
  const auto estimate = EstimateRigid3(points_a, points_b);
  ASSERT_TRUE(estimate.has_value());
  EXPECT_THAT(estimate->rotation, RotationNear(truth.rotation, 1e-9));
  EXPECT_THAT(estimate->translation, EigenNear(truth.translation, 1e-8));
}

TEST(Sim3Test, RefusesDegenerateInput) {
  const std::vector<Eigen::Vector3d> two = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_FALSE(EstimateSim3(two, two).has_value());
  const std::vector<Eigen::Vector3d> collinear = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {5, 0, 0}};
  EXPECT_FALSE(EstimateSim3(collinear, collinear).has_value());
  const std::vector<Eigen::Vector3d> same = {{1, 1, 1}, {1, 1, 1}, {1, 1, 1}};
  EXPECT_FALSE(EstimateSim3(same, same).has_value());
  const std::vector<Eigen::Vector3d> three = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_FALSE(EstimateSim3(three, two).has_value());
  EXPECT_TRUE(EstimateSim3(three, three).has_value());
}

TEST(PrincipalAxesTest, GivesCentroidAxisAndSpread) {
  // A 10 m line along (1, 1, 0) with a 1 m offset across it at one point.
  const Eigen::Vector3d along = Eigen::Vector3d(1, 1, 0).normalized();
  const std::vector<Eigen::Vector3d> points = {
      {0, 0, 0}, 10 * along, 5 * along + Eigen::Vector3d::UnitZ(), 5 * along};
  const PrincipalAxes axes = ComputePrincipalAxes(points);
  EXPECT_THAT(axes.centroid,
              EigenNear(Eigen::Vector3d(5 * along + 0.25 * Eigen::Vector3d::UnitZ()), 1e-12));
  EXPECT_NEAR(std::abs(axes.axis.dot(along)), 1.0, 1e-12);
  EXPECT_GT(axes.singular(0), axes.singular(1));
  EXPECT_GT(axes.singular(1), 0.5);
  EXPECT_NEAR(axes.singular(2), 0.0, 1e-12);
  EXPECT_TRUE(SpreadOffLine(axes, 1e-6));
  EXPECT_FALSE(SpreadOffLine(axes, 0.5));  // the offset is small beside the line
}

TEST(PrincipalAxesTest, LinesAndPointsDoNotSpread) {
  const std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {1, 2, 3}, {2, 4, 6}, {-3, -6, -9}};
  EXPECT_FALSE(SpreadOffLine(ComputePrincipalAxes(line), 1e-9));
  const std::vector<Eigen::Vector3d> same = {{1, 1, 1}, {1, 1, 1}, {1, 1, 1}};
  EXPECT_FALSE(SpreadOffLine(ComputePrincipalAxes(same), 1e-9));
  EXPECT_FALSE(SpreadOffLine(ComputePrincipalAxes({}), 1e-9));
  const std::vector<Eigen::Vector3d> triangle = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_TRUE(SpreadOffLine(ComputePrincipalAxes(triangle), 1e-9));
}

TEST(Rigid3Test, ComposesInvertsAndGivesCentres) {
  Random random = testing::TestRandom();
  const Rigid3d a_from_b(RandomRotation(random), Eigen::Vector3d(1, 2, 3));
  const Rigid3d b_from_c(RandomRotation(random), Eigen::Vector3d(-4, 0.5, 2));
  const Eigen::Vector3d point(0.3, -0.7, 5.0);
  EXPECT_THAT((a_from_b * b_from_c) * point, EigenNear(a_from_b * (b_from_c * point), 1e-12));
  EXPECT_THAT(a_from_b.Inverse() * (a_from_b * point), EigenNear(point, 1e-12));
  // The centre maps to the camera origin.
  EXPECT_THAT(a_from_b * CameraCenterInWorld(a_from_b), EigenNear(Eigen::Vector3d::Zero(), 1e-12));
}

TEST(Sim3Test, TransformPoseKeepsProjections) {
  Random random = testing::TestRandom();
  const Sim3d new_from_old = RandomSim3(random);
  const Rigid3d cam_from_old(RandomRotation(random), Eigen::Vector3d(0.5, -1, 2));
  const Rigid3d cam_from_new = new_from_old.TransformPose(cam_from_old);
  const Eigen::Vector3d point_in_old(1.0, 2.0, 3.0);
  const Eigen::Vector3d before = cam_from_old * point_in_old;
  const Eigen::Vector3d after = cam_from_new * (new_from_old * point_in_old);
  EXPECT_THAT(after, EigenNear(new_from_old.scale * before, 1e-9));
  EXPECT_THAT(CameraCenterInWorld(cam_from_new),
              EigenNear(new_from_old * CameraCenterInWorld(cam_from_old), 1e-9));
  const Sim3d identity_check = new_from_old.Inverse();
  EXPECT_THAT(identity_check * (new_from_old * point_in_old), EigenNear(point_in_old, 1e-9));
}

}  // namespace
}  // namespace bimodal
