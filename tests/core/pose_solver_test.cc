// SVD pose solve, Gauss-Newton refinement with covariance, geometry checks.
#include "reflo/core/pose_solver.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

namespace reflo {
namespace {

std::vector<Eigen::Vector2d> Layout() {
  return {{1.3, -1.7}, {8.5, -1.7}, {4.0, 2.1}, {-2.2, 0.9}, {6.1, 5.5}, {-3.8, -1.3}, {0.5, 7.0}};
}

// The textbook SVD of eq. 28-33 with weights, as an independent reference.
Pose2 SvdReference(const std::vector<PointPair>& pairs) {
  double W = 0;
  Eigen::Vector2d ms = Eigen::Vector2d::Zero(), mt = Eigen::Vector2d::Zero();
  for (const auto& p : pairs) {
    W += p.weight;
    ms += p.weight * p.p_source;
    mt += p.weight * p.p_target;
  }
  ms /= W;
  mt /= W;
  Eigen::Matrix2d H = Eigen::Matrix2d::Zero();
  for (const auto& p : pairs) H += p.weight * (p.p_source - ms) * (p.p_target - mt).transpose();
  Eigen::JacobiSVD<Eigen::Matrix2d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix2d V = svd.matrixV();
  Eigen::Matrix2d R = V * svd.matrixU().transpose();
  if (R.determinant() < 0) {
    V.col(1) *= -1.0;
    R = V * svd.matrixU().transpose();
  }
  const Eigen::Vector2d t = mt - R * ms;
  return Pose2(t.x(), t.y(), std::atan2(R(1, 0), R(0, 0)));
}

TEST(SolveRigid2DTest, ExactRecoveryOfKnownTransforms) {
  for (double theta : {0.0, 0.3, -2.9, kPi, 3.1, -kPi + 1e-9}) {
    const Pose2 T_true(2.5, -7.25, theta);
    std::vector<PointPair> pairs;
    for (const auto& p : Layout()) pairs.push_back({p, T_true * p, 1.0});
    Pose2 T;
    double rms = -1;
    ASSERT_EQ(SolveRigid2D(pairs.data(), pairs.size(), &T, &rms), SolveStatus::kOk);
    EXPECT_NEAR(T.x, T_true.x, 1e-9);
    EXPECT_NEAR(T.y, T_true.y, 1e-9);
    EXPECT_NEAR(NormalizeAngle(T.theta - T_true.theta), 0.0, 1e-12);
    EXPECT_NEAR(rms, 0.0, 1e-9);
  }
}

TEST(SolveRigid2DTest, MatchesTheTextbookSvdWithNoiseAndWeights) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 0.01);
  std::uniform_real_distribution<double> w(0.1, 3.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Pose2 T_true(n(rng) * 100, n(rng) * 100, n(rng) * 300);
    std::vector<PointPair> pairs;
    for (const auto& p : Layout()) pairs.push_back({p, T_true * p + Eigen::Vector2d(n(rng), n(rng)), w(rng)});
    Pose2 T;
    ASSERT_EQ(SolveRigid2D(pairs.data(), pairs.size(), &T, nullptr), SolveStatus::kOk);
    const Pose2 ref = SvdReference(pairs);
    EXPECT_NEAR(T.x, ref.x, 1e-9);
    EXPECT_NEAR(T.y, ref.y, 1e-9);
    EXPECT_NEAR(NormalizeAngle(T.theta - ref.theta), 0.0, 1e-10);
  }
}

TEST(SolveRigid2DTest, WeightsDownweightAnOutlier) {
  const Pose2 T_true(1.0, 2.0, 0.5);
  std::vector<PointPair> pairs;
  for (const auto& p : Layout()) pairs.push_back({p, T_true * p, 1.0});
  pairs[2].p_target += Eigen::Vector2d(0.5, 0.0);
  Pose2 T_unweighted, T_weighted;
  ASSERT_EQ(SolveRigid2D(pairs.data(), pairs.size(), &T_unweighted, nullptr), SolveStatus::kOk);
  pairs[2].weight = 0.0;  // ignored
  ASSERT_EQ(SolveRigid2D(pairs.data(), pairs.size(), &T_weighted, nullptr), SolveStatus::kOk);
  EXPECT_GT(std::hypot(T_unweighted.x - 1.0, T_unweighted.y - 2.0), 0.01);
  EXPECT_NEAR(T_weighted.x, 1.0, 1e-9);
  EXPECT_NEAR(T_weighted.y, 2.0, 1e-9);
}

TEST(SolveRigid2DTest, TwoPointsAreExactButClassifiedFragile) {
  const Pose2 T_true(-1.0, 0.5, 1.2);
  const Eigen::Vector2d a(3, 1), b(5, -2);
  std::vector<PointPair> pairs = {{a, T_true * a, 1.0}, {b, T_true * b, 1.0}};
  Pose2 T;
  ASSERT_EQ(SolveRigid2D(pairs.data(), 2, &T, nullptr), SolveStatus::kOk);
  EXPECT_NEAR(T.x, T_true.x, 1e-9);
  EXPECT_NEAR(T.theta, T_true.theta, 1e-12);
  const Eigen::Vector2d pts[] = {a, b};
  EXPECT_EQ(ClassifyGeometry(pts, 2, 0.5), Geometry::kTwoPoints);
}

TEST(SolveRigid2DTest, NearDegenerateLayouts) {
  const Pose2 T_true(0.3, -0.2, -0.7);
  // Collinear points still determine a rigid transform exactly without noise.
  std::vector<PointPair> line;
  for (int i = 0; i < 5; ++i) {
    const Eigen::Vector2d p(i * 2.0, 0.5 * i * 2.0);
    line.push_back({p, T_true * p, 1.0});
  }
  Pose2 T;
  ASSERT_EQ(SolveRigid2D(line.data(), line.size(), &T, nullptr), SolveStatus::kOk);
  EXPECT_NEAR(T.theta, T_true.theta, 1e-9);
  std::vector<Eigen::Vector2d> pts;
  for (const auto& p : line) pts.push_back(p.p_source);
  EXPECT_EQ(ClassifyGeometry(pts.data(), pts.size(), 0.2), Geometry::kCollinear);
  // A 1 cm bump off the line is still collinear at a 0.2 m spread threshold.
  pts[2].y() += 0.01;
  EXPECT_EQ(ClassifyGeometry(pts.data(), pts.size(), 0.2), Geometry::kCollinear);
  pts[2].y() += 1.5;
  EXPECT_EQ(ClassifyGeometry(pts.data(), pts.size(), 0.2), Geometry::kGood);

  // Points all within 0.1 um: coincident, no rotation information.
  std::vector<PointPair> tiny;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d p(5.0 + 1e-8 * i, 1.0 - 1e-8 * i);
    tiny.push_back({p, T_true * p, 1.0});
  }
  Pose2 untouched(9, 9, 0.9);
  double rms = 42;
  EXPECT_EQ(SolveRigid2D(tiny.data(), tiny.size(), &untouched, &rms), SolveStatus::kDegenerate);
  EXPECT_EQ(untouched.x, 9.0);
  EXPECT_EQ(rms, 42.0);
  std::vector<Eigen::Vector2d> tiny_pts;
  for (const auto& p : tiny) tiny_pts.push_back(p.p_source);
  EXPECT_EQ(ClassifyGeometry(tiny_pts.data(), tiny_pts.size(), 0.01), Geometry::kCoincident);
}

TEST(SolveRigid2DTest, BadInput) {
  Pose2 T(1, 2, 3);
  EXPECT_EQ(SolveRigid2D(nullptr, 0, &T, nullptr), SolveStatus::kTooFewPoints);
  PointPair one{{1, 1}, {2, 2}, 1.0};
  EXPECT_EQ(SolveRigid2D(&one, 1, &T, nullptr), SolveStatus::kTooFewPoints);
  std::vector<PointPair> pairs = {{{1, 1}, {2, 2}, 1.0}, {{3, 1}, {4, 2}, 1.0}, {{0, 5}, {1, 6}, 1.0}};
  auto bad = pairs;
  bad[1].p_target.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(SolveRigid2D(bad.data(), bad.size(), &T, nullptr), SolveStatus::kNonFinite);
  bad = pairs;
  bad[0].weight = std::numeric_limits<double>::infinity();
  EXPECT_EQ(SolveRigid2D(bad.data(), bad.size(), &T, nullptr), SolveStatus::kNonFinite);
  bad = pairs;
  bad[0].weight = bad[1].weight = 0.0;  // one point left
  EXPECT_EQ(SolveRigid2D(bad.data(), bad.size(), &T, nullptr), SolveStatus::kTooFewPoints);
  EXPECT_EQ(T.x, 1.0);  // never overwritten on failure
  EXPECT_TRUE(T.allFinite());
  // Coincident source points.
  std::vector<PointPair> same = {{{1, 1}, {2, 2}, 1.0}, {{1, 1}, {4, 2}, 1.0}};
  EXPECT_EQ(SolveRigid2D(same.data(), 2, &T, nullptr), SolveStatus::kDegenerate);
  EXPECT_EQ(ClassifyGeometry(nullptr, 0, 0.1), Geometry::kCoincident);
  const Eigen::Vector2d nan_pts[] = {{0, 0}, {std::numeric_limits<double>::quiet_NaN(), 1}, {3, 3}};
  EXPECT_EQ(ClassifyGeometry(nan_pts, 3, 0.1), Geometry::kCoincident);
}

std::vector<RangeBearing> Observe(const Pose2& T_map_lidar, double sigma_r, double sigma_b,
                                  std::mt19937* rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<RangeBearing> obs;
  const Pose2 T_lidar_map = T_map_lidar.inverse();
  for (const auto& p : Layout()) {
    const Eigen::Vector2d q = T_lidar_map * p;
    RangeBearing o;
    o.p_map = p;
    o.range = q.norm() + (rng ? sigma_r * n(*rng) : 0.0);
    o.bearing = std::atan2(q.y(), q.x()) + (rng ? sigma_b * n(*rng) : 0.0);
    obs.push_back(o);
  }
  return obs;
}

TEST(GaussNewtonTest, JacobianMatchesNumericDifferentiation) {
  GaussNewtonOptions opt;
  std::mt19937 rng(2);
  const Pose2 T(1.1, -0.4, 2.8);  // near the +-pi wrap of bearings
  for (const RangeBearing& o : Observe(Pose2(0.9, -0.1, 2.5), 0.0, 0.0, nullptr)) {
    Eigen::Vector2d e;
    Eigen::Matrix<double, 2, 3> J;
    ASSERT_TRUE(RangeBearingResidual(o, T, opt, &e, &J));
    const double h = 1e-6;
    for (int k = 0; k < 3; ++k) {
      double dp[3] = {0, 0, 0};
      dp[k] = h;
      Eigen::Vector2d ep, em;
      ASSERT_TRUE(
          RangeBearingResidual(o, Pose2(T.x + dp[0], T.y + dp[1], T.theta + dp[2]), opt, &ep, nullptr));
      ASSERT_TRUE(
          RangeBearingResidual(o, Pose2(T.x - dp[0], T.y - dp[1], T.theta - dp[2]), opt, &em, nullptr));
      const Eigen::Vector2d numeric = (ep - em) / (2 * h);
      // Central differences: truncation ~h^2 * |d3e| and rounding ~eps*|e|/h;
      // residuals are whitened (x 1/sigma ~ 1e3), so compare relatively.
      EXPECT_NEAR(J(0, k), numeric(0), 1e-5 * (1.0 + std::abs(numeric(0)))) << k;
      EXPECT_NEAR(J(1, k), numeric(1), 1e-5 * (1.0 + std::abs(numeric(1)))) << k;
    }
  }
  RangeBearing at_lidar;
  at_lidar.p_map = T.translation();
  Eigen::Vector2d e;
  EXPECT_FALSE(RangeBearingResidual(at_lidar, T, opt, &e, nullptr));
}

TEST(GaussNewtonTest, ExactRecoveryWithoutNoise) {
  const Pose2 T_true(3.0, -1.0, -3.0);
  const auto obs = Observe(T_true, 0, 0, nullptr);
  GaussNewtonOptions opt;
  Pose2 T(3.1, -0.9, -2.95);  // 14 cm / 3 deg away, across the +-pi wrap region
  Eigen::Matrix3d cov;
  double rms = -1;
  ASSERT_EQ(RefinePoseRangeBearing(obs.data(), obs.size(), opt, &T, &cov, &rms), SolveStatus::kOk);
  EXPECT_NEAR(T.x, T_true.x, 1e-9);
  EXPECT_NEAR(T.y, T_true.y, 1e-9);
  EXPECT_NEAR(NormalizeAngle(T.theta - T_true.theta), 0.0, 1e-10);
  EXPECT_NEAR(rms, 0.0, 1e-9);
  EXPECT_TRUE(cov.allFinite());
  EXPECT_GT(cov.determinant(), 0.0);
}

TEST(GaussNewtonTest, CovarianceMatchesEmpiricalScatter) {
  GaussNewtonOptions opt;
  opt.sigma_range = 0.005;
  opt.sigma_bearing = 0.001;
  opt.huber_delta = 0.0;  // pure least squares: the covariance is then exact to first order
  const Pose2 T_true(2.0, 1.0, 0.4);
  std::mt19937 rng(17);
  const int trials = 2000;
  std::vector<Eigen::Vector3d> errs;
  Eigen::Matrix3d cov_model = Eigen::Matrix3d::Zero();
  for (int t = 0; t < trials; ++t) {
    const auto obs = Observe(T_true, opt.sigma_range, opt.sigma_bearing, &rng);
    Pose2 T = T_true;
    Eigen::Matrix3d cov;
    ASSERT_EQ(RefinePoseRangeBearing(obs.data(), obs.size(), opt, &T, &cov, nullptr), SolveStatus::kOk);
    errs.emplace_back(T.x - T_true.x, T.y - T_true.y, NormalizeAngle(T.theta - T_true.theta));
    cov_model += cov / trials;
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& e : errs) mean += e / trials;
  Eigen::Matrix3d cov_emp = Eigen::Matrix3d::Zero();
  for (const auto& e : errs) cov_emp += (e - mean) * (e - mean).transpose() / (trials - 1);
  for (int i = 0; i < 3; ++i) {
    const double ratio = std::sqrt(cov_emp(i, i) / cov_model(i, i));
    std::printf("axis %d: empirical/model std ratio %.4f, mean error %.3g\n", i, ratio, mean(i));
    // The std of a sample std over 2000 trials is ~1.6 %; measured ratios
    // 0.9995 / 1.0145 / 1.0100 (seed 17). Margin: +-8 % (5 sigma).
    EXPECT_NEAR(ratio, 1.0, 0.08) << "axis " << i;
    EXPECT_LT(std::abs(mean(i)), 4.0 * std::sqrt(cov_model(i, i) / trials)) << "bias on axis " << i;
  }
  // Normalised estimation error squared: E[e^T P^-1 e] = 3.
  double nees = 0.0;
  const Eigen::Matrix3d info = cov_model.inverse();
  for (const auto& e : errs) nees += e.dot(info * e) / trials;
  std::printf("NEES %.4f\n", nees);
  EXPECT_NEAR(nees, 3.0, 0.3);  // measured 3.03; std of the mean ~0.055, margin ~5 sigma
}

TEST(GaussNewtonTest, HuberLimitsAWrongMatch) {
  GaussNewtonOptions opt;
  const Pose2 T_true(0.0, 0.0, 0.1);
  auto obs = Observe(T_true, 0, 0, nullptr);
  obs[3].range += 0.3;  // one wrong association, 60 sigma
  Pose2 T_huber = T_true, T_ls = T_true;
  ASSERT_EQ(RefinePoseRangeBearing(obs.data(), obs.size(), opt, &T_huber, nullptr, nullptr),
            SolveStatus::kOk);
  GaussNewtonOptions ls = opt;
  ls.huber_delta = 0.0;
  ASSERT_EQ(RefinePoseRangeBearing(obs.data(), obs.size(), ls, &T_ls, nullptr, nullptr), SolveStatus::kOk);
  const double err_huber = std::hypot(T_huber.x, T_huber.y);
  const double err_ls = std::hypot(T_ls.x, T_ls.y);
  EXPECT_LT(err_huber, 0.5 * err_ls);
}

TEST(GaussNewtonTest, BadInputAndDegenerateGeometry) {
  GaussNewtonOptions opt;
  Pose2 T(1, 1, 0);
  EXPECT_EQ(RefinePoseRangeBearing(nullptr, 0, opt, &T, nullptr, nullptr), SolveStatus::kTooFewPoints);
  auto obs = Observe(Pose2(1, 1, 0), 0, 0, nullptr);
  EXPECT_EQ(RefinePoseRangeBearing(obs.data(), 1, opt, &T, nullptr, nullptr), SolveStatus::kTooFewPoints);
  auto bad = obs;
  bad[2].range = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(RefinePoseRangeBearing(bad.data(), bad.size(), opt, &T, nullptr, nullptr),
            SolveStatus::kNonFinite);
  Pose2 nan_pose(std::numeric_limits<double>::quiet_NaN(), 0, 0);
  EXPECT_EQ(RefinePoseRangeBearing(obs.data(), obs.size(), opt, &nan_pose, nullptr, nullptr),
            SolveStatus::kNonFinite);
  // Every map point at the same place: the heading is not observable.
  for (auto& o : bad) {
    o.p_map = Eigen::Vector2d(4, 4);
    o.range = std::hypot(3.0, 3.0);
    o.bearing = kPi / 4;
  }
  Pose2 keep(1, 1, 0);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Constant(7.0);
  EXPECT_EQ(RefinePoseRangeBearing(bad.data(), bad.size(), opt, &keep, &cov, nullptr),
            SolveStatus::kDegenerate);
  EXPECT_EQ(keep.x, 1.0);
  EXPECT_EQ(cov(0, 0), 7.0);
}

TEST(GaussNewtonTest, OptionsValidate) {
  GaussNewtonOptions o;
  EXPECT_TRUE(o.Validate().ok());
  o.sigma_range = 0.0;
  EXPECT_NE(o.Validate().message().find("sigma_range"), std::string::npos);
  o = GaussNewtonOptions();
  o.max_iterations = 0;
  EXPECT_NE(o.Validate().message().find("max_iterations"), std::string::npos);
  o = GaussNewtonOptions();
  o.sigma_bearing = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(o.Validate().ok());
}

}  // namespace
}  // namespace reflo
