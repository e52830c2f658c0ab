#include "shared/radio/empirical_models.h"

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "shared/util/error.h"
#include "tests/helpers/expect_input_error.h"
#include "tests/helpers/random.h"

namespace bimodal {
namespace {

// The reference values below were computed independently of the code (with
// python3's math module) from the formulas written beside them.
constexpr double kTolDb = 1e-9;

RadioCell MakeCell(double height_m) {
  RadioCell cell;
  cell.cell_id = "c";
  cell.position_in_enu = Eigen::Vector2d(100.0, -200.0);
  cell.height_m = height_m;
  return cell;
}

// The place `horizontal_m` from the mast, along a (0.6, 0.8) bearing.
Eigen::Vector2d At(const RadioCell& cell, double horizontal_m) {
  return cell.position_in_enu + horizontal_m * Eigen::Vector2d(0.6, 0.8);
}

// The horizontal distance at which the link is `link_m` long.
double GroundFor(double link_m, double height_difference_m) {
  return std::sqrt(link_m * link_m - height_difference_m * height_difference_m);
}

Cost231HataModel Hata(double frequency_mhz, bool metropolitan = false) {
  Cost231HataOptions options;
  options.frequency_mhz = frequency_mhz;
  options.metropolitan = metropolitan;
  return Cost231HataModel(options);
}

Tr38901Model Tr38901(Tr38901Scenario scenario, LineOfSight condition, double frequency_mhz) {
  Tr38901Options options;
  options.scenario = scenario;
  options.condition = condition;
  options.frequency_mhz = frequency_mhz;
  return Tr38901Model(options);
}

// The six variants: COST-231 Hata medium city and metropolitan, and the four
// TR 38.901 ones.
std::vector<std::unique_ptr<PropagationModel>> AllVariants(double frequency_mhz) {
  std::vector<std::unique_ptr<PropagationModel>> models;
  for (const bool metropolitan : {false, true}) {
    models.push_back(std::make_unique<Cost231HataModel>(Hata(frequency_mhz, metropolitan)));
  }
  for (const Tr38901Scenario scenario : {Tr38901Scenario::kUma, Tr38901Scenario::kUmi}) {
    for (const LineOfSight condition : {LineOfSight::kLos, LineOfSight::kNlos}) {
      models.push_back(std::make_unique<Tr38901Model>(Tr38901(scenario, condition, frequency_mhz)));
    }
  }
  return models;
}

TEST(Cost231HataModel, PathLossMatchesHandComputedValuesAt1800Mhz) {
  const Cost231HataModel model = Hata(1800.0);
  const PropagationModel& base = model;
  EXPECT_EQ(base.name(), "cost231-hata");
  // hb 30 m, hm 1.5 m, f 1800 MHz; log10 1800 = 3.255272505103306,
  // log10 30 = 1.4771212547196624:
  //   a(1.5) = (1.1 * 3.2552725 - 0.7) * 1.5 - (1.56 * 3.2552725 - 0.8) = 0.04297452545929836
  //   L(1 km) = 46.3 + 33.9 * 3.2552725 - 13.82 * 1.4771213 - a(1.5) = 136.19694765731703
  //   L(5 km) = L(1 km) + (44.9 - 6.55 * 1.4771213) * log10 5 = 160.81806525570798
  // The link is 3D: the ground distance is sqrt(d^2 - 28.5^2).
  const RadioCell cell = MakeCell(30.0);
  EXPECT_NEAR(model.PathLossDb(cell, GroundFor(1000.0, 28.5), 1.5), 136.19694765731703, kTolDb);
  EXPECT_NEAR(model.PathLossDb(cell, GroundFor(5000.0, 28.5), 1.5), 160.81806525570798, kTolDb);
  // Received power = EIRP (55 dBm default) - L.
  EXPECT_NEAR(base.MeanRssDbm(cell, At(cell, GroundFor(5000.0, 28.5)), 1.5),
              55.0 - 160.81806525570798, kTolDb);
  // Metropolitan: Cm = 3 dB.
  EXPECT_NEAR(Hata(1800.0, true).PathLossDb(cell, GroundFor(5000.0, 28.5), 1.5), 163.81806525570798,
              kTolDb);
}

TEST(Cost231HataModel, OkumuraHataConstantsBelow1500Mhz) {
  const Cost231HataModel model = Hata(900.0);
  // f 900 MHz, hm 1.5 m; log10 900 = 2.9542425094393248:
  //   a(1.5) = (1.1 * 2.9542425 - 0.7) * 1.5 - (1.56 * 2.9542425 - 0.8) = 0.015881825849539677
  //   hb 30 m, 1 km: L = 69.55 + 26.16 * 2.9542425 - 13.82 * 1.4771213 - a = 126.40328648085746
  //   hb 50 m, 3 km (log10 50 = 1.6989700043360187, log10 3 = 0.47712125471966244):
  //     L = 69.55 + 26.16 * 2.9542425 - 13.82 * 1.69897 - a + (44.9 - 6.55 * 1.69897) * 0.4771213
  //       = 139.45055481176308
  EXPECT_NEAR(model.PathLossDb(MakeCell(30.0), GroundFor(1000.0, 28.5), 1.5), 126.40328648085746,
              kTolDb);
  EXPECT_NEAR(model.PathLossDb(MakeCell(50.0), GroundFor(3000.0, 48.5), 1.5), 139.45055481176308,
              kTolDb);
  // Metropolitan below 1500 MHz: no Cm, Hata's large-city a(1.5) =
  // 3.2 (log10 17.625)^2 - 4.97 = 3.2 * 1.2461291256634364^2 - 4.97 = -0.0009190469544941848,
  // so L = 139.45055481176308 + 0.015881825849539677 + 0.0009190469544941848 = 139.4673556845671.
  EXPECT_NEAR(Hata(900.0, true).PathLossDb(MakeCell(50.0), GroundFor(3000.0, 48.5), 1.5),
              139.4673556845671, kTolDb);
}

TEST(Cost231HataModel, CellValuesOverrideTheDefaults) {
  const Cost231HataModel model;  // 55 dBm, 900 MHz, 8 dB
  const RadioCell bare = MakeCell(30.0);
  const Eigen::Vector2d place = At(bare, 2000.0);
  const double default_dbm = model.MeanRssDbm(bare, place, 1.5);
  EXPECT_NEAR(default_dbm, 55.0 - Hata(900.0).PathLossDb(bare, 2000.0, 1.5), kTolDb);

  RadioCell own_eirp = bare;
  own_eirp.eirp_dbm = 40.0;
  EXPECT_NEAR(model.MeanRssDbm(own_eirp, place, 1.5), default_dbm - 15.0, kTolDb);
  RadioCell own_frequency = bare;
  own_frequency.frequency_mhz = 1800.0;
  EXPECT_EQ(model.FrequencyMhz(own_frequency), 1800.0);
  EXPECT_NEAR(model.MeanRssDbm(own_frequency, place, 1.5),
              55.0 - Hata(1800.0).PathLossDb(bare, 2000.0, 1.5), kTolDb);

  // Out-of-range cell frequencies are clamped into [1, 6000] MHz; NaN is absent.
  RadioCell odd = bare;
  odd.frequency_mhz = 1.0e5;
  EXPECT_EQ(model.FrequencyMhz(odd), 6000.0);
  EXPECT_NEAR(model.PathLossDb(odd, 2000.0, 1.5), Hata(6000.0).PathLossDb(bare, 2000.0, 1.5),
              kTolDb);
  odd.frequency_mhz = -5.0;
  EXPECT_EQ(model.FrequencyMhz(odd), 1.0);
  EXPECT_TRUE(std::isfinite(model.PathLossDb(odd, 2000.0, 1.5)));
  odd.frequency_mhz = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(model.FrequencyMhz(odd), 900.0);

  EXPECT_EQ(model.ShadowingSigmaDb(bare), 8.0);
  RadioCell calibrated = bare;
  calibrated.shadowing_sigma_db = 3.5;
  EXPECT_EQ(model.ShadowingSigmaDb(calibrated), 3.5);
}

TEST(Cost231HataModel, ClampsDistanceAndHeights) {
  const Cost231HataModel model = Hata(900.0);
  // Within min_distance_m (20 m) of the antenna the loss is the 20 m loss.
  const RadioCell low = MakeCell(10.0);
  const double at_20m = model.PathLossDb(low, GroundFor(20.0, 8.5), 1.5);
  EXPECT_EQ(model.PathLossDb(low, 0.0, 1.5), at_20m);
  EXPECT_EQ(model.PathLossDb(low, 5.0, 1.5), at_20m);
  EXPECT_GT(model.PathLossDb(low, GroundFor(21.0, 8.5), 1.5), at_20m);
  // An antenna below 1 m enters the formula as 1 m (log10 1 = 0), its link
  // distance as it is: 0.5 m mast, 1.5 m phone, 1 km link:
  //   L = 69.55 + 26.16 * 2.9542425 - 0 - 0.015881825849539677 = 146.8171022210832.
  EXPECT_NEAR(model.PathLossDb(MakeCell(0.5), GroundFor(1000.0, 1.0), 1.5), 146.8171022210832,
              kTolDb);
  EXPECT_TRUE(std::isfinite(model.PathLossDb(MakeCell(0.0), 500.0, 1.5)));
  // A phone below 1 m enters a(hm) as 1 m: Hata's large-city
  // a(1) = 3.2 (log10 11.75)^2 - 4.97 = -1.3060606848816776, finite at 0 m.
  const Cost231HataModel large_city = Hata(900.0, true);
  const RadioCell mast = MakeCell(30.0);
  const double link_m = std::hypot(1000.0, 30.0);
  EXPECT_NEAR(large_city.PathLossDb(mast, 1000.0, 0.0),
              69.55 + 26.16 * std::log10(900.0) - 13.82 * std::log10(30.0) + 1.3060606848816776 +
                  (44.9 - 6.55 * std::log10(30.0)) * std::log10(link_m / 1000.0),
              kTolDb);
}

TEST(Tr38901Model, UmaLosBeforeAndAfterTheBreakpoint) {
  const Tr38901Model model = Tr38901(Tr38901Scenario::kUma, LineOfSight::kLos, 3500.0);
  // hBS 25 m, hUT 1.5 m, fc 3.5 GHz: d'BP = 4 * 24 * 0.5 * 3.5e9 / 3e8 = 560 m.
  EXPECT_NEAR(Tr38901Model::BreakpointDistanceM(25.0, 1.5, 3500.0), 560.0, 1e-9);
  const RadioCell cell = MakeCell(25.0);
  // d2D 200 m: d3D = hypot(200, 23.5), PL1 = 28 + 22 log10 d3D + 20 log10 3.5
  //   = 89.56952539860097.
  EXPECT_NEAR(model.PathLossDb(cell, 200.0, 1.5), 89.56952539860097, kTolDb);
  // d2D 2 km: d3D = hypot(2000, 23.5),
  //   PL2 = 28 + 40 log10 d3D + 20 log10 3.5 - 9 log10(560^2 + 23.5^2) = 121.44949825558956.
  EXPECT_NEAR(model.PathLossDb(cell, 2000.0, 1.5), 121.44949825558956, kTolDb);
  EXPECT_NEAR(model.MeanRssDbm(cell, At(cell, 2000.0), 1.5), 55.0 - 121.44949825558956, kTolDb);
}

TEST(Tr38901Model, UmiLosBeforeAndAfterTheBreakpoint) {
  const Tr38901Model model = Tr38901(Tr38901Scenario::kUmi, LineOfSight::kLos, 3500.0);
  // hBS 10 m, hUT 1.5 m, fc 3.5 GHz: d'BP = 4 * 9 * 0.5 * 3.5e9 / 3e8 = 210 m.
  EXPECT_NEAR(Tr38901Model::BreakpointDistanceM(10.0, 1.5, 3500.0), 210.0, 1e-9);
  const RadioCell cell = MakeCell(10.0);
  // d2D 100 m: PL1 = 32.4 + 21 log10 hypot(100, 8.5) + 20 log10 3.5 = 85.31418910250133.
  EXPECT_NEAR(model.PathLossDb(cell, 100.0, 1.5), 85.31418910250133, kTolDb);
  // d2D 1 km: PL2 = 32.4 + 40 log10 hypot(1000, 8.5) + 20 log10 3.5
  //   - 9.5 log10(210^2 + 8.5^2) = 119.15306796598135.
  EXPECT_NEAR(model.PathLossDb(cell, 1000.0, 1.5), 119.15306796598135, kTolDb);
}

TEST(Tr38901Model, NlosIsTheLargerOfTheLosAndNlosLaws) {
  const Tr38901Model uma_nlos = Tr38901(Tr38901Scenario::kUma, LineOfSight::kNlos, 3500.0);
  const Tr38901Model umi_nlos = Tr38901(Tr38901Scenario::kUmi, LineOfSight::kNlos, 3500.0);
  const Tr38901Model umi_nlos_900 = Tr38901(Tr38901Scenario::kUmi, LineOfSight::kNlos, 900.0);
  // UMa, hBS 25 m, hUT 1.5 m, 1 km, 3.5 GHz:
  //   PL' = 13.54 + 39.08 log10 hypot(1000, 23.5) + 20 log10 3.5 - 0 = 141.66604604998784,
  //   above PL_LOS = PL2 = 109.41189477469499.
  const RadioCell macro = MakeCell(25.0);
  EXPECT_NEAR(uma_nlos.PathLossDb(macro, 1000.0, 1.5), 141.66604604998784, kTolDb);
  // UMi, hBS 10 m, 1 km, 3.5 GHz:
  //   PL' = 35.3 log10 hypot(1000, 8.5) + 22.4 + 21.3 log10 3.5 = 139.88920314240715.
  const RadioCell micro = MakeCell(10.0);
  EXPECT_NEAR(umi_nlos.PathLossDb(micro, 1000.0, 1.5), 139.88920314240715, kTolDb);
  // UMi at 0.9 GHz, 100 km (extrapolated): d'BP = 54 m, and the LOS law's
  // 40 dB/decade overtakes PL' = 197.9253655064394, so the max is
  //   PL2 = 32.4 + 40 log10 hypot(1e5, 8.5) + 20 log10 0.9 - 9.5 log10(54^2 + 8.5^2)
  //       = 198.46838943386646.
  EXPECT_NEAR(umi_nlos_900.PathLossDb(micro, 1.0e5, 1.5), 198.46838943386646, kTolDb);
}

TEST(Tr38901Model, LosBranchesMeetAtTheBreakpoint) {
  for (const Tr38901Scenario scenario : {Tr38901Scenario::kUma, Tr38901Scenario::kUmi}) {
    for (const double frequency_mhz : {900.0, 1800.0, 3500.0, 28000.0}) {
      const Tr38901Model model = Tr38901(scenario, LineOfSight::kLos, frequency_mhz);
      for (const double height_m : {10.0, 25.0, 35.0}) {
        const RadioCell cell = MakeCell(height_m);
        const double breakpoint_m = Tr38901Model::BreakpointDistanceM(height_m, 1.5, frequency_mhz);
        if (breakpoint_m < 20.0) continue;
        const double before = model.PathLossDb(cell, breakpoint_m * (1.0 - 1e-9), 1.5);
        const double after = model.PathLossDb(cell, breakpoint_m * (1.0 + 1e-9), 1.5);
        EXPECT_LE(before, after);
        EXPECT_NEAR(before, after, 1e-6) << "f " << frequency_mhz << ", hBS " << height_m;
      }
    }
  }
}

TEST(Tr38901Model, LossIsConstantBelowTenMetres) {
  for (const auto& model : AllVariants(1800.0)) {
    const auto* tr38901 = dynamic_cast<const Tr38901Model*>(model.get());
    if (tr38901 == nullptr) continue;
    const RadioCell cell = MakeCell(25.0);
    const double at_10m = tr38901->PathLossDb(cell, 10.0, 1.5);
    EXPECT_EQ(tr38901->PathLossDb(cell, 0.0, 1.5), at_10m) << model->name();
    EXPECT_EQ(tr38901->PathLossDb(cell, 4.0, 1.5), at_10m) << model->name();
    EXPECT_GT(tr38901->PathLossDb(cell, 10.5, 1.5), at_10m) << model->name();
  }
}

TEST(Tr38901Model, ReceiverAtOrBelowTheEnvironmentHeightStaysFinite) {
  // h'UT = 1 - 1 = 0 is clamped to 0.01 m: d'BP = 4 * 24 * 0.01 * 0.9e9 / 3e8 = 2.88 m.
  EXPECT_NEAR(Tr38901Model::BreakpointDistanceM(25.0, 1.0, 900.0), 2.88, 1e-12);
  EXPECT_EQ(Tr38901Model::BreakpointDistanceM(25.0, 0.2, 900.0),
            Tr38901Model::BreakpointDistanceM(25.0, 1.0, 900.0));
  EXPECT_GT(Tr38901Model::BreakpointDistanceM(0.0, 0.0, 900.0), 0.0);
  for (const auto& model : AllVariants(900.0)) {
    for (const double receiver_height_m : {0.0, 0.5, 1.0}) {
      for (const double cell_height_m : {0.0, 1.0, 25.0}) {
        const RadioCell cell = MakeCell(cell_height_m);
        for (const double ground_m : {0.0, 10.0, 300.0, 5000.0}) {
          EXPECT_TRUE(std::isfinite(model->MeanRssDbm(cell, At(cell, ground_m), receiver_height_m)))
              << model->name() << ", hUT " << receiver_height_m << ", hBS " << cell_height_m;
        }
      }
    }
  }
}

TEST(Tr38901Model, NamesAndTableShadowing) {
  const struct {
    Tr38901Scenario scenario;
    LineOfSight condition;
    std::string name;
    double sigma_db;
  } cases[] = {
      {Tr38901Scenario::kUma, LineOfSight::kLos, "3gpp-38.901-uma-los", 4.0},
      {Tr38901Scenario::kUma, LineOfSight::kNlos, "3gpp-38.901-uma-nlos", 6.0},
      {Tr38901Scenario::kUmi, LineOfSight::kLos, "3gpp-38.901-umi-los", 4.0},
      {Tr38901Scenario::kUmi, LineOfSight::kNlos, "3gpp-38.901-umi-nlos", 7.82},
  };
  const RadioCell bare = MakeCell(25.0);
  RadioCell calibrated = bare;
  calibrated.shadowing_sigma_db = 2.5;
  for (const auto& c : cases) {
    Tr38901Options options;
    options.scenario = c.scenario;
    options.condition = c.condition;
    const Tr38901Model table(options);
    EXPECT_EQ(table.name(), c.name);
    EXPECT_EQ(table.ShadowingSigmaDb(bare), c.sigma_db) << c.name;
    EXPECT_EQ(table.ShadowingSigmaDb(calibrated), 2.5) << c.name;
    options.shadowing_sigma_db = 5.0;
    const Tr38901Model configured(options);
    EXPECT_EQ(configured.ShadowingSigmaDb(bare), 5.0) << c.name;
    EXPECT_EQ(configured.ShadowingSigmaDb(calibrated), 2.5) << c.name;
  }
}

TEST(Tr38901Model, CellValuesOverrideTheDefaults) {
  const Tr38901Model model;  // UMa NLOS, 55 dBm, 900 MHz
  const RadioCell bare = MakeCell(25.0);
  const Eigen::Vector2d place = At(bare, 800.0);
  const double default_dbm = model.MeanRssDbm(bare, place, 1.5);
  RadioCell own_eirp = bare;
  own_eirp.eirp_dbm = 46.0;
  EXPECT_NEAR(model.MeanRssDbm(own_eirp, place, 1.5), default_dbm - 9.0, kTolDb);
  RadioCell own_frequency = bare;
  own_frequency.frequency_mhz = 3500.0;
  const Tr38901Model at_3500 = Tr38901(Tr38901Scenario::kUma, LineOfSight::kNlos, 3500.0);
  EXPECT_NEAR(model.MeanRssDbm(own_frequency, place, 1.5), at_3500.MeanRssDbm(bare, place, 1.5),
              kTolDb);
  // Cell frequencies outside 0.5-100 GHz are clamped into it; NaN is absent.
  RadioCell odd = bare;
  odd.frequency_mhz = 100.0;
  EXPECT_EQ(model.FrequencyMhz(odd), 500.0);
  EXPECT_NEAR(
      model.PathLossDb(odd, 800.0, 1.5),
      Tr38901(Tr38901Scenario::kUma, LineOfSight::kNlos, 500.0).PathLossDb(bare, 800.0, 1.5),
      kTolDb);
  odd.frequency_mhz = 2.0e5;
  EXPECT_EQ(model.FrequencyMhz(odd), 100000.0);
  odd.frequency_mhz = -1.0;
  EXPECT_EQ(model.FrequencyMhz(odd), 500.0);
  odd.frequency_mhz = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(model.FrequencyMhz(odd), 900.0);
}

TEST(Tr38901Model, LosProbability) {
  for (const Tr38901Scenario scenario : {Tr38901Scenario::kUma, Tr38901Scenario::kUmi}) {
    for (const double d2d_m : {0.0, 5.0, 18.0}) {
      EXPECT_EQ(Tr38901Model::LosProbability(scenario, d2d_m, 1.5), 1.0);
    }
    double previous = 1.0;
    for (double d2d_m = 18.5; d2d_m <= 5000.0; d2d_m *= 1.05) {
      const double p = Tr38901Model::LosProbability(scenario, d2d_m, 1.5);
      EXPECT_LT(p, previous) << "d2D " << d2d_m;
      EXPECT_GT(p, 0.0);
      previous = p;
    }
  }
  // 100 m, hUT 1.5 m (C' = 0):
  //   UMa: 18/100 + exp(-100/63) (1 - 18/100) = 0.34767083684423117
  //   UMi: 18/100 + exp(-100/36) (1 - 18/100) = 0.23098474969813537
  EXPECT_NEAR(Tr38901Model::LosProbability(Tr38901Scenario::kUma, 100.0, 1.5), 0.34767083684423117,
              1e-12);
  EXPECT_NEAR(Tr38901Model::LosProbability(Tr38901Scenario::kUmi, 100.0, 1.5), 0.23098474969813537,
              1e-12);
  // UMa, hUT 20 m: C' = 0.7^1.5, times (1 + C' 5/4 (100/100)^3 exp(-100/150))
  //   = 0.4783467914494069.
  EXPECT_NEAR(Tr38901Model::LosProbability(Tr38901Scenario::kUma, 100.0, 20.0), 0.4783467914494069,
              1e-12);
  // The hUT = 23 m product is 1.0065 just past 18 m: capped; above 23 m as 23 m.
  EXPECT_EQ(Tr38901Model::LosProbability(Tr38901Scenario::kUma, 18.001, 23.0), 1.0);
  EXPECT_EQ(Tr38901Model::LosProbability(Tr38901Scenario::kUma, 300.0, 40.0),
            Tr38901Model::LosProbability(Tr38901Scenario::kUma, 300.0, 23.0));
}

TEST(EmpiricalModels, MeanPowerNeverIncreasesWithDistance) {
  for (const double frequency_mhz : {900.0, 1800.0, 3500.0}) {
    for (const auto& model : AllVariants(frequency_mhz)) {
      for (const double height_m : {10.0, 15.0, 25.0, 35.0, 50.0}) {
        for (const double receiver_height_m : {1.0, 1.5, 5.0}) {
          const RadioCell cell = MakeCell(height_m);
          double previous_dbm = model->MeanRssDbm(cell, cell.position_in_enu, receiver_height_m);
          int increases = 0;
          for (double ground_m = 0.0; ground_m <= 20000.0;
               ground_m += std::max(0.25, 0.002 * ground_m)) {
            const double dbm = model->MeanRssDbm(cell, At(cell, ground_m), receiver_height_m);
            if (!(dbm <= previous_dbm)) ++increases;
            previous_dbm = dbm;
          }
          EXPECT_EQ(increases, 0) << model->name() << ", f " << frequency_mhz << ", hBS "
                                  << height_m << ", hUT " << receiver_height_m;
          // And it does fall over the range.
          EXPECT_LT(model->MeanRssDbm(cell, At(cell, 20000.0), receiver_height_m),
                    model->MeanRssDbm(cell, At(cell, 100.0), receiver_height_m));
        }
      }
    }
  }
}

TEST(EmpiricalModels, HorizontalDistanceInvertsTheMeanPower) {
  Random random = testing::TestRandom();
  for (const double frequency_mhz : {900.0, 1800.0, 3500.0}) {
    for (const auto& model : AllVariants(frequency_mhz)) {
      for (int trial = 0; trial < 100; ++trial) {
        RadioCell cell = MakeCell(random.Uniform(10.0, 50.0));
        cell.eirp_dbm = random.Uniform(30.0, 60.0);
        const double receiver_height_m = random.Uniform(1.0, 3.0);
        // 25 m to 20 km: beyond both models' flat zones near the mast.
        const double ground_m = std::pow(10.0, random.Uniform(std::log10(25.0), std::log10(2e4)));
        const double rss_dbm = model->MeanRssDbm(cell, At(cell, ground_m), receiver_height_m);
        EXPECT_NEAR(model->HorizontalDistanceM(cell, rss_dbm, receiver_height_m), ground_m,
                    1e-6 * ground_m)
            << model->name() << ", trial " << trial;
      }
    }
  }
}

TEST(EmpiricalModels, HorizontalDistanceIsZeroAtOrAboveTheMeanAtTheMastFoot) {
  for (const auto& model : AllVariants(1800.0)) {
    const RadioCell cell = MakeCell(30.0);
    const double at_foot_dbm = model->MeanRssDbm(cell, cell.position_in_enu, 1.5);
    // The closed form may round to a few micrometres at exactly that power.
    EXPECT_NEAR(model->HorizontalDistanceM(cell, at_foot_dbm, 1.5), 0.0, 1e-5) << model->name();
    EXPECT_EQ(model->HorizontalDistanceM(cell, at_foot_dbm + 5.0, 1.5), 0.0) << model->name();
    EXPECT_GT(model->HorizontalDistanceM(cell, at_foot_dbm - 0.1, 1.5), 0.0) << model->name();
  }
}

TEST(Cost231HataOptions, CheckNamesTheField) {
  EXPECT_NO_THROW(Cost231HataOptions().Check());
  using testing::ExpectCheckFails;
  ExpectCheckFails<Cost231HataOptions>([](auto& o) { o.eirp_dbm = INFINITY; }, "eirp_dbm");
  ExpectCheckFails<Cost231HataOptions>([](auto& o) { o.frequency_mhz = 0.0; }, "frequency_mhz");
  ExpectCheckFails<Cost231HataOptions>([](auto& o) { o.frequency_mhz = 6000.5; }, "frequency_mhz");
  ExpectCheckFails<Cost231HataOptions>([](auto& o) { o.frequency_mhz = std::nan(""); },
                                       "frequency_mhz");
  ExpectCheckFails<Cost231HataOptions>([](auto& o) { o.shadowing_sigma_db = -0.1; },
                                       "shadowing_sigma_db");
  ExpectCheckFails<Cost231HataOptions>([](auto& o) { o.min_distance_m = 0.0; }, "min_distance_m");
  Cost231HataOptions edge;
  edge.frequency_mhz = 6000.0;
  EXPECT_NO_THROW(edge.Check());
  Cost231HataOptions bad;
  bad.min_distance_m = -1.0;
  EXPECT_THROW(Cost231HataModel{bad}, ConfigError);
}

TEST(Tr38901Options, CheckNamesTheField) {
  EXPECT_NO_THROW(Tr38901Options().Check());
  using testing::ExpectCheckFails;
  ExpectCheckFails<Tr38901Options>([](auto& o) { o.scenario = static_cast<Tr38901Scenario>(7); },
                                   "scenario");
  ExpectCheckFails<Tr38901Options>([](auto& o) { o.condition = static_cast<LineOfSight>(7); },
                                   "condition");
  ExpectCheckFails<Tr38901Options>([](auto& o) { o.eirp_dbm = std::nan(""); }, "eirp_dbm");
  ExpectCheckFails<Tr38901Options>([](auto& o) { o.frequency_mhz = 499.0; }, "frequency_mhz");
  ExpectCheckFails<Tr38901Options>([](auto& o) { o.frequency_mhz = 100001.0; }, "frequency_mhz");
  ExpectCheckFails<Tr38901Options>([](auto& o) { o.shadowing_sigma_db = -1.0; },
                                   "shadowing_sigma_db");
  ExpectCheckFails<Tr38901Options>([](auto& o) { o.shadowing_sigma_db = INFINITY; },
                                   "shadowing_sigma_db");
  for (const double edge_mhz : {500.0, 100000.0}) {
    Tr38901Options edge;
    edge.frequency_mhz = edge_mhz;
    EXPECT_NO_THROW(edge.Check());
  }
  Tr38901Options bad;
  bad.frequency_mhz = 400.0;
  EXPECT_THROW(Tr38901Model{bad}, ConfigError);
}

}  // namespace
}  // namespace bimodal
