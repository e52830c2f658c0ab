#include "shared/radio/propagation.h"

#include <cmath>

#include <gtest/gtest.h>

#include "shared/util/error.h"
#include "tests/helpers/expect_input_error.h"
#include "tests/helpers/random.h"

namespace bimodal {
namespace {

RadioCell MakeCell(double height_m, std::optional<double> ref_power_dbm,
                   std::optional<double> path_loss_exponent) {
  RadioCell cell;
  cell.cell_id = "c";
  cell.position_in_enu = Eigen::Vector2d(100.0, -200.0);
  cell.height_m = height_m;
  cell.ref_power_dbm = ref_power_dbm;
  cell.path_loss_exponent = path_loss_exponent;
  return cell;
}

TEST(LogDistanceModel, MeanPowerMatchesHandComputedValues) {
  const LogDistanceModel model;
  const PropagationModel& base = model;  // used through the interface
  EXPECT_EQ(base.name(), "log-distance");
  // Antenna 1.5 m high, phone 1.5 m: d = |(60, 80)| = 100 m, so
  // P = 10 - 10 * 3 * 2 = -50 dBm.
  const RadioCell level = MakeCell(1.5, 10.0, 3.0);
  EXPECT_NEAR(base.MeanRssDbm(level, level.position_in_enu + Eigen::Vector2d(60.0, 80.0), 1.5),
              -50.0, 1e-12);
  // Antenna 41.5 m, phone 1.5 m, 30 m away: d = hypot(30, 40) = 50 m, so
  // P = 10 - 30 log10(50) = 10 - 30 * 1.69897000433602 = -40.9691001300806.
  const RadioCell mast = MakeCell(41.5, 10.0, 3.0);
  EXPECT_NEAR(base.MeanRssDbm(mast, mast.position_in_enu + Eigen::Vector2d(0.0, -30.0), 1.5),
              -40.9691001300806, 1e-9);
  // The receiver height counts: a phone at 11.5 m sees d = hypot(30, 30).
  EXPECT_NEAR(base.MeanRssDbm(mast, mast.position_in_enu + Eigen::Vector2d(0.0, -30.0), 11.5),
              10.0 - 30.0 * std::log10(30.0 * std::sqrt(2.0)), 1e-9);
}

TEST(LogDistanceModel, CellValuesOverrideTheModelDefaults) {
  LogDistanceOptions options;
  options.ref_power_dbm = 15.0;
  options.path_loss_exponent = 3.5;
  options.shadowing_sigma_db = 6.0;
  const LogDistanceModel model(options);
  const Eigen::Vector2d offset(60.0, 80.0);  // 100 m; both heights 1.5 m
  const RadioCell bare = MakeCell(1.5, std::nullopt, std::nullopt);
  EXPECT_NEAR(model.MeanRssDbm(bare, bare.position_in_enu + offset, 1.5), 15.0 - 70.0, 1e-12);
  const RadioCell own_p0 = MakeCell(1.5, 5.0, std::nullopt);
  EXPECT_NEAR(model.MeanRssDbm(own_p0, own_p0.position_in_enu + offset, 1.5), 5.0 - 70.0, 1e-12);
  const RadioCell own_n = MakeCell(1.5, std::nullopt, 2.0);
  EXPECT_NEAR(model.MeanRssDbm(own_n, own_n.position_in_enu + offset, 1.5), 15.0 - 40.0, 1e-12);
  EXPECT_EQ(model.ShadowingSigmaDb(bare), 6.0);
  RadioCell calibrated = bare;
  calibrated.shadowing_sigma_db = 3.5;
  EXPECT_EQ(model.ShadowingSigmaDb(calibrated), 3.5);
}

TEST(LogDistanceModel, PowerFallsTenNDecibelsPerDecadeOfLinkDistance) {
  const LogDistanceModel model;
  for (const double n : {2.0, 3.5, 4.7}) {
    const RadioCell mast = MakeCell(41.5, 10.0, n);  // 40 m above the phone
    double previous_dbm = model.MeanRssDbm(mast, mast.position_in_enu, 1.5);
    for (double link_m = 50.0; link_m <= 5000.0; link_m *= 1.5) {
      // Ground distances for link distances d and 10 d.
      const auto at = [&](double d) -> Eigen::Vector2d {
        const double ground_m = std::sqrt(d * d - 40.0 * 40.0);
        return mast.position_in_enu + ground_m * Eigen::Vector2d(0.28, 0.96);
      };
      const double near_dbm = model.MeanRssDbm(mast, at(link_m), 1.5);
      EXPECT_NEAR(model.MeanRssDbm(mast, at(10.0 * link_m), 1.5) - near_dbm, -10.0 * n, 1e-9)
          << "n " << n << ", d " << link_m;
      EXPECT_LT(near_dbm, previous_dbm);  // strictly falling with distance
      previous_dbm = near_dbm;
    }
  }
}

TEST(LogDistanceModel, AntennaDirectionIsIgnored) {
  const LogDistanceModel model;
  const RadioCell omni = MakeCell(30.0, 12.0, 3.2);
  RadioCell sector = omni;
  sector.azimuth_deg = 90.0;
  sector.beamwidth_deg = 65.0;
  const Eigen::Vector2d offsets[] = {Eigen::Vector2d(300.0, 0.0), Eigen::Vector2d(-300.0, 0.0),
                                     Eigen::Vector2d(0.0, 300.0)};
  for (const Eigen::Vector2d& offset : offsets) {
    EXPECT_EQ(model.MeanRssDbm(sector, sector.position_in_enu + offset, 1.5),
              model.MeanRssDbm(omni, omni.position_in_enu + offset, 1.5));
  }
  EXPECT_EQ(model.HorizontalDistanceM(sector, -80.0, 1.5),
            model.HorizontalDistanceM(omni, -80.0, 1.5));
}

TEST(LogDistanceModel, DistanceIsClampedAtTheMinimum) {
  const RadioCell cell = MakeCell(1.5, 10.0, 3.0);
  // Right at the antenna: d = 0 is clamped to 1 m, log10(1) = 0.
  EXPECT_NEAR(LogDistanceModel().MeanRssDbm(cell, cell.position_in_enu, 1.5), 10.0, 1e-12);
  LogDistanceOptions options;
  options.min_distance_m = 10.0;
  const LogDistanceModel clamped(options);
  const Eigen::Vector2d near = cell.position_in_enu + Eigen::Vector2d(3.0, 4.0);  // 5 m
  EXPECT_NEAR(clamped.MeanRssDbm(cell, near, 1.5), 10.0 - 30.0, 1e-12);
}

TEST(LogDistanceModel, HorizontalDistanceInvertsTheMeanPower) {
  const LogDistanceModel model;
  // Hand-computed: -50 dBm with P0 10, n 3 is d = 10^(60 / 30) = 100 m; with
  // a 40 m height difference the ground distance is sqrt(100^2 - 40^2).
  const RadioCell mast = MakeCell(41.5, 10.0, 3.0);
  EXPECT_NEAR(model.HorizontalDistanceM(mast, -50.0, 1.5), std::sqrt(8400.0), 1e-9);
  // Round trip over random places and cells.
  Random random = testing::TestRandom();
  for (int trial = 0; trial < 200; ++trial) {
    const RadioCell cell =
        MakeCell(random.Uniform(0.0, 60.0), random.Uniform(-10.0, 30.0), random.Uniform(2.0, 5.0));
    const double receiver_height_m = random.Uniform(0.0, 3.0);
    const double ground_m = std::pow(10.0, random.Uniform(1.0, 4.0));  // 10 m to 10 km
    const double angle = random.Uniform(0.0, 2.0 * M_PI);
    const Eigen::Vector2d position =
        cell.position_in_enu + ground_m * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    const double rss_dbm = model.MeanRssDbm(cell, position, receiver_height_m);
    EXPECT_NEAR(model.HorizontalDistanceM(cell, rss_dbm, receiver_height_m), ground_m,
                1e-9 * ground_m + 1e-7)
        << "trial " << trial;
  }
}

TEST(LogDistanceModel, HorizontalDistanceIsZeroAtOrAboveTheStrongestMean) {
  const LogDistanceModel model;
  const RadioCell mast = MakeCell(41.5, 10.0, 3.0);
  const double at_foot_dbm = model.MeanRssDbm(mast, mast.position_in_enu, 1.5);
  // At exactly that power, 10^x rounds d to 40 m (1 + ~1e-15), which
  // sqrt(d^2 - 40^2) turns into up to 40 * sqrt(2e-15) = 2e-6 m.
  EXPECT_NEAR(model.HorizontalDistanceM(mast, at_foot_dbm, 1.5), 0.0, 1e-5);
  EXPECT_EQ(model.HorizontalDistanceM(mast, at_foot_dbm + 5.0, 1.5), 0.0);
  EXPECT_GT(model.HorizontalDistanceM(mast, at_foot_dbm - 0.1, 1.5), 0.0);
  // Within the clamp (antenna at phone height) likewise.
  const RadioCell level = MakeCell(1.5, 10.0, 3.0);
  EXPECT_EQ(model.HorizontalDistanceM(level, 10.0, 1.5), 0.0);
}

TEST(LogDistanceOptions, CheckNamesTheField) {
  EXPECT_NO_THROW(LogDistanceOptions().Check());
  using testing::ExpectCheckFails;
  ExpectCheckFails<LogDistanceOptions>([](auto& o) { o.ref_power_dbm = std::nan(""); },
                                       "ref_power_dbm");
  ExpectCheckFails<LogDistanceOptions>([](auto& o) { o.path_loss_exponent = 0.0; },
                                       "path_loss_exponent");
  ExpectCheckFails<LogDistanceOptions>([](auto& o) { o.shadowing_sigma_db = -1.0; },
                                       "shadowing_sigma_db");
  ExpectCheckFails<LogDistanceOptions>([](auto& o) { o.min_distance_m = 0.0; }, "min_distance_m");
  LogDistanceOptions bad;
  bad.min_distance_m = -1.0;
  EXPECT_THROW(LogDistanceModel{bad}, ConfigError);
}

}  // namespace
}  // namespace bimodal
