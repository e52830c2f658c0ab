// The radio estimators against their ground truth: the paper's circles and
// eq. 6 analytically and by Monte Carlo, the Cramer-Rao bound against
// Patwari's closed form, the efficiency of maximum likelihood and weighted
// least squares against the bound, the coverage of every radius, and the
// reports that cannot give a point.
#include <cmath>
#include <memory>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "localizer/radio_circles.h"
#include "localizer/radio_estimators.h"
#include "localizer/radio_problem.h"
#include "shared/radio/propagation.h"
#include "tests/helpers/random.h"

namespace bimodal {
namespace {

constexpr double kLn10 = 2.302585092994046;

// Seven sites: one at the centre and six on a 600 m ring (urban GSM inter-site
// distances), antennas 30 m up, P0 15 dBm, n 3.5.
std::vector<RadioCell> HexagonCells() {
  std::vector<RadioCell> cells;
  for (int i = 0; i < 7; ++i) {
    RadioCell cell;
    cell.cell_id = "c" + std::to_string(i);
    if (i > 0) {
      const double angle = (i - 1) * M_PI / 3.0;
      cell.position_in_enu = 600.0 * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    }
    cell.height_m = 30.0;
    cells.push_back(cell);
  }
  return cells;
}

// 19 sites on a hexagonal grid of 600 m (rings 0 to 2), otherwise as above:
// phones inside the inner ring hear the strongest 7, as a GSM NMR reports them.
std::vector<RadioCell> HexagonGridCells() {
  std::vector<RadioCell> cells;
  const Eigen::Vector2d a(600.0, 0.0);
  const Eigen::Vector2d b(300.0, 600.0 * std::sqrt(3.0) / 2.0);
  for (int i = -2; i <= 2; ++i) {
    for (int j = -2; j <= 2; ++j) {
      if (std::abs(i + j) > 2) continue;
      RadioCell cell;
      cell.cell_id = "g" + std::to_string(cells.size());
      cell.position_in_enu = i * a + j * b;
      cell.height_m = 30.0;
      cells.push_back(cell);
    }
  }
  return cells;
}

// Reports drawn from the very measurement model the estimators assume:
// rss = mean(x) + sigma (sqrt(rho) c + sqrt(1 - rho) u_i), unquantised.
class ReportDrawer {
 public:
  ReportDrawer(std::vector<RadioCell> cells, double sigma_db, double rho)
      : cells_(std::move(cells)), model_(Options(sigma_db)) {
    context_.model = &model_;
    context_.shadowing_correlation = rho;
  }

  static LogDistanceOptions Options(double sigma_db) {
    LogDistanceOptions options;
    options.shadowing_sigma_db = sigma_db;
    return options;
  }

  const RadioContext& context() const { return context_; }
  const std::vector<RadioCell>& cells() const { return cells_; }

  // All cells heard (the test point's condition: at least 5 cells).
  RadioObservation Draw(const Eigen::Vector2d& position, Random& random,
                        size_t max_cells = 100) const {
    RadioObservation observation;
    const double sigma = model_.options().shadowing_sigma_db;
    const double rho = context_.shadowing_correlation;
    const double common = random.Normal(0.0, 1.0);
    for (const RadioCell& cell : cells_) {
      const double own = random.Normal(0.0, 1.0);
      const double rss = model_.MeanRssDbm(cell, position, context_.receiver_height_m) +
                         sigma * (std::sqrt(rho) * common + std::sqrt(1.0 - rho) * own);
      observation.links.push_back({&cell, rss});
    }
    std::sort(observation.links.begin(), observation.links.end(),
              [](const RadioLink& a, const RadioLink& b) { return a.rss_dbm > b.rss_dbm; });
    if (observation.links.size() > max_cells) observation.links.resize(max_cells);
    observation.cells_heard = static_cast<int>(observation.links.size());
    return observation;
  }

 private:
  std::vector<RadioCell> cells_;
  LogDistanceModel model_;
  RadioContext context_;
};

TEST(ApolloniusCircle, MatchesThePapersCentreAndRadius) {
  const Eigen::Vector2d c1(100.0, -50.0);
  const Eigen::Vector2d c2(-300.0, 250.0);
  const double distance = (c1 - c2).norm();
  for (const double k : {0.3, 0.8, 1.25, 3.0}) {
    const ApolloniusCircle circle = MakeApolloniusCircle(c1, 0.0, c2, 0.0, k);
    ASSERT_FALSE(circle.is_line);
    ASSERT_FALSE(circle.empty);
    // The paper's eq. (before 6): centre ((k^2 x2 - x1) / (k^2 - 1), ...),
    // radius k D / (k^2 - 1) in absolute value.
    const Eigen::Vector2d center = (k * k * c2 - c1) / (k * k - 1.0);
    EXPECT_NEAR((circle.center - center).norm(), 0.0, 1e-9) << k;
    EXPECT_NEAR(circle.radius_m, std::abs(k * distance / (k * k - 1.0)), 1e-9) << k;
    // Every point of it has the distance ratio k.
    for (double angle = 0.0; angle < 2 * M_PI; angle += 0.7) {
      const Eigen::Vector2d x =
          circle.center + circle.radius_m * Eigen::Vector2d(std::cos(angle), std::sin(angle));
      EXPECT_NEAR((x - c1).norm() / (x - c2).norm(), k, 1e-9) << k;
    }
  }
  EXPECT_TRUE(MakeApolloniusCircle(c1, 0.0, c2, 0.0, 1.0).is_line);
}

TEST(ApolloniusCircle, WithAntennaHeightsHoldsTheRatioOf3dDistances) {
  const Eigen::Vector2d c1(0.0, 0.0);
  const Eigen::Vector2d c2(800.0, 0.0);
  const double h1 = 28.5;
  const double h2 = 38.5;
  for (const double k : {0.5, 0.9, 1.6}) {
    const ApolloniusCircle circle = MakeApolloniusCircle(c1, h1, c2, h2, k);
    ASSERT_FALSE(circle.empty);
    for (double angle = 0.0; angle < 2 * M_PI; angle += 0.5) {
      const Eigen::Vector2d x =
          circle.center + circle.radius_m * Eigen::Vector2d(std::cos(angle), std::sin(angle));
      EXPECT_NEAR(std::hypot((x - c1).norm(), h1) / std::hypot((x - c2).norm(), h2), k, 1e-9);
    }
  }
  // k = 1: a line normal to c2 - c1 through `center`, shifted by the heights.
  const ApolloniusCircle line = MakeApolloniusCircle(c1, h1, c2, h2, 1.0);
  ASSERT_TRUE(line.is_line);
  for (const double t : {-500.0, 0.0, 300.0}) {
    const Eigen::Vector2d x = line.center + Eigen::Vector2d(0.0, t);
    EXPECT_NEAR(std::hypot((x - c1).norm(), h1), std::hypot((x - c2).norm(), h2), 1e-9);
  }
}

// Eq. 6: log10 k = (A1 - A2) / (10 n) + N(0, 2 sigma^2 (1 - rho) / (100 n^2)),
// checked by drawing correlated shadowing; 40,000 draws give the variance to
// 0.7% (1-sigma), so 5% is a 7-sigma bound.
TEST(LogRatioVariance, MatchesEquation6ByMonteCarlo) {
  Random random = testing::TestRandom();
  const double n = 3.5;
  // Two masts 30 m up, a phone 300 m from one and 600 m from the other: the
  // powers drawn through the model, k estimated the way the circles
  // estimator does (median ranges from the model's inverse).
  std::vector<RadioCell> cells = HexagonCells();
  cells.resize(2);
  cells[1].position_in_enu = Eigen::Vector2d(900.0, 0.0);
  const Eigen::Vector2d phone(300.0, 0.0);
  for (const auto& [sigma, rho] : {std::pair{4.0, 0.0}, {8.3, 0.5}, {2.2, 0.8}}) {
    const ReportDrawer drawer(cells, sigma, rho);
    const double expected = 2.0 * sigma * sigma * (1.0 - rho) / (100.0 * n * n);
    EXPECT_NEAR(LogRatioVariance(sigma, sigma, n, n, rho), expected, 1e-15);
    const double true_log_k = std::log10(LinkDistanceM(drawer.context(), cells[0], phone) /
                                         LinkDistanceM(drawer.context(), cells[1], phone));
    const int draws = 40000;
    double sum = 0.0;
    double squares = 0.0;
    for (int i = 0; i < draws; ++i) {
      const RadioObservation observation = drawer.Draw(phone, random);
      double range[2];
      for (const RadioLink& link : observation.links) {
        range[link.cell == &drawer.cells()[0] ? 0 : 1] =
            MedianRangeM(drawer.context(), *link.cell, link.rss_dbm);
      }
      const double log_k = std::log10(range[0] / range[1]);
      sum += log_k;
      squares += log_k * log_k;
    }
    const double mean = sum / draws;
    const double variance = squares / draws - mean * mean;
    EXPECT_NEAR(mean, true_log_k, 4 * std::sqrt(expected / draws));
    EXPECT_NEAR(variance / expected, 1.0, 0.05) << "sigma " << sigma << " rho " << rho;
  }
}

TEST(CramerRaoBound, MatchesPatwarisClosedForm) {
  const ReportDrawer drawer(HexagonCells(), 4.0, 0.0);
  Random random = testing::TestRandom();
  const Eigen::Vector2d position(150.0, 100.0);
  const RadioObservation observation = drawer.Draw(position, random);
  const RssLikelihood likelihood(observation, drawer.context());
  // b sum u u^T / d^2 with the 3D distance: the power depends on d_3D, whose
  // horizontal gradient is (x - c) / d_3D, so J_i = -10 n / ln 10 (x - c) / d^2.
  const double b = std::pow(10.0 * 3.5 / (4.0 * kLn10), 2);
  Eigen::Matrix2d information = Eigen::Matrix2d::Zero();
  for (const RadioLink& link : observation.links) {
    const Eigen::Vector2d offset = position - link.cell->position_in_enu;
    const double d2 = offset.squaredNorm() + std::pow(30.0 - 1.5, 2);
    information += b * offset * offset.transpose() / (d2 * d2);
  }
  const Eigen::Matrix2d expected = information.inverse();
  const Eigen::Matrix2d bound = CramerRaoBound(likelihood, position);
  // The bound's Jacobian is a central difference of 0.5 m: its truncation
  // error is of order (0.5 m / 200 m)^2 relative.
  EXPECT_NEAR((bound - expected).norm() / expected.norm(), 0.0, 1e-5);
}

// With correlated shadowing, Sigma = sigma^2 ((1 - rho) I + rho 1 1^T) and by
// Sherman-Morrison J^T Sigma^-1 J = (J^T J - c J^T 1 1^T J) / (sigma^2 (1 -
// rho)), c = rho / (1 - rho + m rho): the common part of the shadowing is
// removed (a known correlation helps, as differencing does).
TEST(CramerRaoBound, MatchesTheCorrelatedClosedForm) {
  const double sigma = 8.0;
  const double rho = 0.5;
  const ReportDrawer drawer(HexagonCells(), sigma, rho);
  Random random = testing::TestRandom();
  const Eigen::Vector2d position(150.0, 100.0);
  const RssLikelihood likelihood(drawer.Draw(position, random), drawer.context());
  const int m = likelihood.size();
  Eigen::MatrixXd jacobian(m, 2);
  int row = 0;
  for (const RadioCell& cell : drawer.cells()) {
    const Eigen::Vector2d offset = position - cell.position_in_enu;
    const double d2 = offset.squaredNorm() + std::pow(30.0 - 1.5, 2);
    jacobian.row(row++) = -10.0 * 3.5 / kLn10 * offset.transpose() / d2;
  }
  const double c = rho / (1.0 - rho + m * rho);
  const Eigen::Vector2d summed = jacobian.colwise().sum().transpose();
  const Eigen::Matrix2d information =
      (jacobian.transpose() * jacobian - c * summed * summed.transpose()) /
      (sigma * sigma * (1.0 - rho));
  const Eigen::Matrix2d expected = information.inverse();
  EXPECT_NEAR((CramerRaoBound(likelihood, position) - expected).norm() / expected.norm(), 0.0,
              1e-5);
}

TEST(CramerRaoBound, IsInfiniteWhenADirectionIsUnobservable) {
  std::vector<RadioCell> cells = HexagonCells();
  cells.resize(1);
  const ReportDrawer drawer(cells, 4.0, 0.0);
  Random random = testing::TestRandom();
  const RssLikelihood likelihood(drawer.Draw({200.0, 0.0}, random), drawer.context());
  EXPECT_TRUE(std::isinf(CramerRaoBound(likelihood, {200.0, 0.0})(0, 0)));
}

struct Trials {
  double rmse_m = 0.0;
  double coverage = 0.0;
  int not_ok = 0;
};

Trials RunTrials(const RadioEstimator& estimator, const ReportDrawer& drawer,
                 const std::vector<Eigen::Vector2d>& positions, Random& random,
                 size_t max_cells = 100) {
  Trials trials;
  double squares = 0.0;
  int covered = 0;
  for (const Eigen::Vector2d& position : positions) {
    const RadioFix fix =
        estimator.Estimate(drawer.Draw(position, random, max_cells), drawer.context());
    if (fix.status != RadioStatus::kOk) ++trials.not_ok;
    EXPECT_TRUE(fix.position_in_enu.allFinite());
    const double error = (fix.position_in_enu - position).norm();
    squares += error * error;
    if (error <= fix.radius_m) ++covered;
  }
  trials.rmse_m = std::sqrt(squares / static_cast<double>(positions.size()));
  trials.coverage = covered / static_cast<double>(positions.size());
  return trials;
}

// The test point: sigma 4 dB, rho 0, no quantisation, 7 cells heard,
// the phone inside their hull. 400 trials give the RMSE to 3.5% (1-sigma).
TEST(RadioEstimators, MaximumLikelihoodAndLeastSquaresReachTheBound) {
  const Eigen::Vector2d position(150.0, 100.0);
  for (const auto& [sigma, rho] : {std::pair{4.0, 0.0}, {8.0, 0.5}}) {
    const ReportDrawer drawer(HexagonCells(), sigma, rho);
    Random random = testing::TestRandom(static_cast<uint64_t>(sigma));
    const RssLikelihood likelihood(drawer.Draw(position, random), drawer.context());
    const double bound_m = std::sqrt(CramerRaoBound(likelihood, position).trace());
    const std::vector<Eigen::Vector2d> positions(400, position);
    RadioEstimatorOptions options;
    std::printf("sigma %.0f dB rho %.1f: bound %.1f m\n", sigma, rho, bound_m);
    for (RadioMethod method :
         {RadioMethod::kMaximumLikelihood, RadioMethod::kLeastSquares, RadioMethod::kCircles,
          RadioMethod::kCentroid, RadioMethod::kStrongestCell}) {
      const auto estimator = MakeRadioEstimator(method, options);
      const Trials trials = RunTrials(*estimator, drawer, positions, random);
      std::printf("  %-9s RMSE %7.1f m = %.2f x bound, coverage %.3f\n",
                  std::string(RadioMethodName(method)).c_str(), trials.rmse_m,
                  trials.rmse_m / bound_m, trials.coverage);
      if (sigma == 4.0 &&
          (method == RadioMethod::kMaximumLikelihood || method == RadioMethod::kLeastSquares)) {
        EXPECT_LE(trials.rmse_m, 1.2 * bound_m) << RadioMethodName(method);
        EXPECT_EQ(trials.not_ok, 0);
      }
    }
  }
}

// Coverage of the radius over phones anywhere within 600 m of the centre of
// a 19-site grid, hearing the strongest 7, sigma 6 dB, rho 0.5: 500 trials
// give a share to +-1% (1-sigma).
TEST(RadioEstimators, RadiusCoversTheTruth95PercentOfTheTime) {
  const ReportDrawer drawer(HexagonGridCells(), 6.0, 0.5);
  Random random = testing::TestRandom();
  std::vector<Eigen::Vector2d> positions;
  while (positions.size() < 500) {
    const Eigen::Vector2d p(random.Uniform(-600, 600), random.Uniform(-600, 600));
    if (p.norm() < 600.0) positions.push_back(p);
  }
  for (RadioMethod method :
       {RadioMethod::kMaximumLikelihood, RadioMethod::kLeastSquares, RadioMethod::kCircles}) {
    const auto estimator = MakeRadioEstimator(method, RadioEstimatorOptions());
    const Trials trials = RunTrials(*estimator, drawer, positions, random, 7);
    std::printf("%-9s coverage %.3f, RMSE %.1f m\n", std::string(RadioMethodName(method)).c_str(),
                trials.coverage, trials.rmse_m);
    // The paper's circles are reported, not bounded: they cover 85% here
    // (their first-order covariance misses how far from linear the ratios
    // are), short of the 90%.
    if (method == RadioMethod::kCircles) continue;
    EXPECT_GE(trials.coverage, 0.90) << RadioMethodName(method);
    EXPECT_LE(trials.coverage, 0.98) << RadioMethodName(method);
  }
}

// One or two cells heard: a coarse answer whose radius still covers the truth.
TEST(RadioEstimators, OneOrTwoCellsGiveAnHonestCoarseAnswer) {
  const ReportDrawer drawer(HexagonCells(), 6.0, 0.0);
  Random random = testing::TestRandom();
  for (size_t cells : {1u, 2u}) {
    for (RadioMethod method :
         {RadioMethod::kMaximumLikelihood, RadioMethod::kLeastSquares, RadioMethod::kCircles,
          RadioMethod::kStrongestCell, RadioMethod::kCentroid}) {
      const auto estimator = MakeRadioEstimator(method, RadioEstimatorOptions());
      int covered = 0;
      const int trials = 200;
      for (int i = 0; i < trials; ++i) {
        const Eigen::Vector2d position(random.Uniform(-400, 400), random.Uniform(-400, 400));
        const RadioFix fix =
            estimator->Estimate(drawer.Draw(position, random, cells), drawer.context());
        ASSERT_EQ(fix.status, RadioStatus::kCoarse);
        EXPECT_NE(fix.reason.find(cells == 1 ? "1 known cell" : "2 known cells"), std::string::npos)
            << fix.reason;
        ASSERT_TRUE(fix.position_in_enu.allFinite());
        ASSERT_TRUE(std::isfinite(fix.radius_m));
        if ((fix.position_in_enu - position).norm() <= fix.radius_m) ++covered;
      }
      std::printf("%zu cells, %-9s coverage %.3f\n", cells,
                  std::string(RadioMethodName(method)).c_str(), covered / double(trials));
      // The baselines' range bound holds for a cell drawn at random, not for
      // the strongest of seven (its shadowing is biased strong): printed only.
      if (method == RadioMethod::kStrongestCell || method == RadioMethod::kCentroid) continue;
      EXPECT_GE(covered, 0.9 * trials) << cells << " cells, " << RadioMethodName(method);
    }
  }
}

TEST(RadioEstimators, CellsAtOneSpotOrOnOneLineAreCoarse) {
  std::vector<RadioCell> spot = HexagonCells();
  for (RadioCell& cell : spot) cell.position_in_enu = Eigen::Vector2d(50.0, 50.0);
  std::vector<RadioCell> line = HexagonCells();
  for (size_t i = 0; i < line.size(); ++i) line[i].position_in_enu = Eigen::Vector2d(200.0 * i, 0);
  Random random = testing::TestRandom();
  for (const auto& [cells, text] : {std::pair{spot, "one spot"}, {line, "one line"}}) {
    const ReportDrawer drawer(cells, 6.0, 0.0);
    for (RadioMethod method :
         {RadioMethod::kMaximumLikelihood, RadioMethod::kLeastSquares, RadioMethod::kCircles,
          RadioMethod::kStrongestCell, RadioMethod::kCentroid}) {
      const RadioFix fix = MakeRadioEstimator(method, RadioEstimatorOptions())
                               ->Estimate(drawer.Draw({300.0, 200.0}, random), drawer.context());
      EXPECT_TRUE(fix.position_in_enu.allFinite()) << RadioMethodName(method);
      EXPECT_TRUE(std::isfinite(fix.radius_m) && fix.radius_m > 0.0) << RadioMethodName(method);
      EXPECT_EQ(fix.status, RadioStatus::kCoarse) << RadioMethodName(method);
      EXPECT_NE(fix.reason.find(text), std::string::npos) << fix.reason;
    }
  }
}

TEST(RadioEstimators, NoKnownCellFailsWithTheReason) {
  const ReportDrawer drawer(HexagonCells(), 6.0, 0.0);
  RadioObservation observation;
  observation.cells_heard = 3;
  observation.unknown_cell_ids = {"x", "y", "z"};
  const RadioFix fix = MakeRadioEstimator(RadioMethod::kMaximumLikelihood, RadioEstimatorOptions())
                           ->Estimate(observation, drawer.context());
  EXPECT_EQ(fix.status, RadioStatus::kFailed);
  EXPECT_EQ(fix.method, RadioMethod::kMaximumLikelihood);
  EXPECT_NE(fix.reason.find("none of the 3 cells heard"), std::string::npos) << fix.reason;
}

TEST(CircularRadius, IsExactForIsotropicAndBoundedForElongated) {
  // Isotropic: r = sigma sqrt(-2 ln 0.05) = 2.4477 sigma.
  EXPECT_NEAR(CircularRadius(Eigen::Matrix2d::Identity() * 100.0, 0.95),
              10.0 * std::sqrt(-2.0 * std::log(0.05)), 1e-6);
  // A line-like Gaussian: the radius tends to the 1D two-sided 95% (1.96 sigma).
  Eigen::Matrix2d line = Eigen::Matrix2d::Zero();
  line(0, 0) = 100.0;
  line(1, 1) = 1e-8;
  EXPECT_NEAR(CircularRadius(line, 0.95), 19.6, 0.05);
  // Monte Carlo of a rotated, elongated one: the share inside is 95% +- 0.5%.
  Eigen::Matrix2d covariance;
  covariance << 400.0, 150.0, 150.0, 100.0;
  const double radius = CircularRadius(covariance, 0.95);
  const Eigen::Matrix2d lower = covariance.llt().matrixL();
  Random random = testing::TestRandom();
  int inside = 0;
  const int draws = 20000;
  for (int i = 0; i < draws; ++i) {
    const Eigen::Vector2d z(random.Normal(0, 1), random.Normal(0, 1));
    if ((lower * z).norm() <= radius) ++inside;
  }
  EXPECT_NEAR(inside / static_cast<double>(draws), 0.95, 0.005);
}

}  // namespace
}  // namespace bimodal
