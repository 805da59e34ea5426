#include "reflo/core/scan_twist.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "reflo/core/localizer.h"
#include "reflo/core/motion_model.h"
#include "reflo/core/reflector_extractor.h"
#include "synthetic_scan.h"

namespace reflo {
namespace {

// Matches of a synthetic scan taken while turning: every detection against the
// reflector nearest to it under the true end pose.
std::vector<TimedMatch> TurningScanMatches(const Eigen::Vector3d& twist, const Pose2& T_vehicle_lidar,
                                           Pose2* T_map_lidar_end, double* t_end) {
  const ReflectorMap map = testing::HallMap();
  testing::SyntheticScanner scanner;
  scanner.T_vehicle_lidar = T_vehicle_lidar;
  const Pose2 start(7.0, 4.0, 0.6);
  const Scan scan = testing::MakeScan(scanner, map, start, twist, 10.0);
  *t_end = scan.EndTime();
  *T_map_lidar_end = start * ExpSE2(twist, *t_end - scan.stamp) * T_vehicle_lidar;
  ReflectorExtractor extractor{ExtractorOptions()};
  std::vector<Detection> detections;
  extractor.Extract(scan, &detections);
  std::vector<TimedMatch> out;
  for (const Detection& d : detections) {
    const Eigen::Vector2d p_end = DeskewToEnd(d.p_lidar, d.time, *t_end, twist, T_vehicle_lidar);
    const Eigen::Vector2d q = *T_map_lidar_end * p_end;
    for (const Reflector& r : map.reflectors) {
      if ((r.position - q).norm() < 0.05) out.push_back(TimedMatch{d.p_lidar, d.time, r.position});
    }
  }
  return out;
}

TEST(ScanTwistTest, RecoversTheYawRateOfAnExactTurningScan) {
  for (double omega : {-1.4, -0.5, 0.3, 1.4}) {
    const Eigen::Vector3d twist(2.6, 0.0, omega);
    const Pose2 T_vehicle_lidar(0.3, 0.0, 0.0);
    Pose2 T_end;
    double t_end = 0.0;
    const std::vector<TimedMatch> m = TurningScanMatches(twist, T_vehicle_lidar, &T_end, &t_end);
    ASSERT_GE(m.size(), 8u);
    // Start from a yaw rate 0.5 rad/s off and a heading 0.3 deg off.
    const Eigen::Vector3d guess(2.6, 0.0, omega + 0.5);
    ScanTwistResult r;
    ASSERT_TRUE(EstimateScanYawRate(m.data(), static_cast<int>(m.size()), t_end, t_end - 0.025, 0.0, guess,
                                    Pose2(T_end.x, T_end.y, T_end.theta + 0.005), T_vehicle_lidar,
                                    &r));
    std::printf("omega %.2f: estimated %.4f (sigma %.4f), heading error %.5f rad\n", omega, r.yaw_rate,
                r.sigma_yaw_rate, NormalizeAngle(r.T_map_lidar.theta - T_end.theta));
    EXPECT_NEAR(r.yaw_rate, omega, 0.03) << omega;
    // Measured: up to 6.4e-4 rad (the centres of a turning scan's reflectors); margin 1.5x.
    EXPECT_NEAR(NormalizeAngle(r.T_map_lidar.theta - T_end.theta), 0.0, 1e-3);
    EXPECT_NEAR(r.yaw_accel, 0.0, 2.0);  // constant yaw rate
    EXPECT_LT(r.sigma_yaw_rate, 0.05);
  }
}

TEST(ScanTwistTest, EachMatchIsWeighedByItsOwnBearingNoise) {
  // A far reflector hit by one beam has its bearing quantised to the beam: 60 mm
  // across the ray at 15 m. Weighed with that centre's bearing sigma, it must not
  // decide the yaw rate; weighed like the others it does.
  const Eigen::Vector3d twist(2.6, 0.0, 0.8);
  const Pose2 T_vehicle_lidar(0.3, 0.0, 0.0);
  Pose2 T_end;
  double t_end = 0.0;
  std::vector<TimedMatch> m = TurningScanMatches(twist, T_vehicle_lidar, &T_end, &t_end);
  ASSERT_GE(m.size(), 8u);
  auto solve = [&](double far_sigma_bearing) {
    m.back().sigma_bearing = far_sigma_bearing;
    ScanTwistResult r;
    EXPECT_TRUE(EstimateScanYawRate(m.data(), static_cast<int>(m.size()), t_end, t_end - 0.025, 0.0, twist,
                                    T_end, T_vehicle_lidar, &r));
    return r.yaw_rate;
  };
  const double alone = solve(m.back().sigma_bearing);
  TimedMatch far = m.front();
  const Eigen::Vector2d dir = far.p_lidar.normalized();
  far.p_lidar = 15.0 * dir + 0.060 * Eigen::Vector2d(-dir.y(), dir.x());
  far.p_map = T_end * DeskewToEnd(15.0 * dir, far.time, t_end, twist, T_vehicle_lidar);
  m.push_back(far);
  const double weighed = solve(0.004), uniform = solve(TimedMatch().sigma_bearing);
  std::printf("yaw rate 0.8: %.4f without the far centre, %.4f with it at its own sigma, %.4f at the others'\n",
              alone, weighed, uniform);
  // Measured: 0.7736 / 0.7774 / 0.8173 (pulled 0.044 by the far centre). Margin: about a quarter of that pull.
  EXPECT_NEAR(weighed, alone, 0.3 * std::abs(uniform - alone));
  EXPECT_GT(std::abs(uniform - alone), 0.03);
}

TEST(ScanTwistTest, JacobianMatchesNumericDerivatives) {
  const Pose2 T_vehicle_lidar(0.3, 0.05, 0.02);
  const Eigen::Vector3d twist(1.5, 0.1, 0.0);
  const TimedMatch m{{4.0, -2.5}, 9.97, {11.0, 3.0}, 0.006, 0.0015};
  const double q[5] = {7.2, 4.1, 0.7, 0.9, 3.0};
  Eigen::Vector2d r;
  Eigen::Matrix<double, 2, 5> J;
  ScanTwistResidual(m, q, 10.0, 9.975, twist, T_vehicle_lidar, &r, &J);
  const double step[5] = {1e-6, 1e-6, 1e-7, 1e-6, 1e-5};
  for (int k = 0; k < 5; ++k) {
    double qp[5], qm[5];
    for (int j = 0; j < 5; ++j) qp[j] = qm[j] = q[j];
    qp[k] += step[k];
    qm[k] -= step[k];
    Eigen::Vector2d rp, rm;
    ScanTwistResidual(m, qp, 10.0, 9.975, twist, T_vehicle_lidar, &rp, nullptr);
    ScanTwistResidual(m, qm, 10.0, 9.975, twist, T_vehicle_lidar, &rm, nullptr);
    const Eigen::Vector2d numeric = (rp - rm) / (2.0 * step[k]);
    // Analytic in every column (the motion ones were forward differences, good to 1e-4).
    EXPECT_LT((J.col(k) - numeric).norm(), 1e-6 * std::max(1.0, numeric.norm())) << "column " << k;
  }
}

TEST(ScanTwistTest, FullTwistJacobianMatchesNumericDerivatives) {
  const Pose2 T_vehicle_lidar(0.3, 0.05, 0.02);
  const TimedMatch m{{-9.0, 1.5}, 9.955, {-2.0, 6.0}, 0.02, 0.0013};
  const double q[6] = {7.2, 4.1, 0.7, -1.9, 0.2, 0.3};
  Eigen::Vector2d r;
  Eigen::Matrix<double, 2, 6> J;
  ScanTwistFullResidual(m, q, 10.0, T_vehicle_lidar, &r, &J);
  const double step[6] = {1e-6, 1e-6, 1e-7, 1e-5, 1e-5, 1e-5};
  for (int k = 0; k < 6; ++k) {
    double qp[6], qm[6];
    for (int j = 0; j < 6; ++j) qp[j] = qm[j] = q[j];
    qp[k] += step[k];
    qm[k] -= step[k];
    Eigen::Vector2d rp, rm;
    ScanTwistFullResidual(m, qp, 10.0, T_vehicle_lidar, &rp, nullptr);
    ScanTwistFullResidual(m, qm, 10.0, T_vehicle_lidar, &rm, nullptr);
    const Eigen::Vector2d numeric = (rp - rm) / (2.0 * step[k]);
    EXPECT_LT((J.col(k) - numeric).norm(), 1e-4 * std::max(1.0, numeric.norm())) << "column " << k;
  }
}

TEST(ScanTwistTest, RecoversTheTwistOfAReversingScanFromNoVelocity) {
  // A vehicle backing at 2 m/s, as after a blind stretch: every reflector of
  // the hall is matched, the de-skew starts from zero velocity (a track that
  // knows none), and the scan's own twist must come out of the fit.
  for (const Eigen::Vector3d& twist :
       {Eigen::Vector3d(-2.0, 0.0, 0.0), Eigen::Vector3d(-1.5, 0.0, 0.4), Eigen::Vector3d(2.6, 0.0, -0.3)}) {
    const Pose2 T_vehicle_lidar(0.3, 0.0, 0.0);
    Pose2 T_end;
    double t_end = 0.0;
    const std::vector<TimedMatch> m = TurningScanMatches(twist, T_vehicle_lidar, &T_end, &t_end);
    ASSERT_GE(m.size(), 8u);
    ScanTwistFit fit;
    ASSERT_TRUE(EstimateScanTwist(m.data(), static_cast<int>(m.size()), t_end, Eigen::Vector3d::Zero(),
                                  Eigen::Vector3d(2.0, 2.0, 1.0), Pose2(T_end.x + 0.05, T_end.y - 0.03, T_end.theta),
                                  T_vehicle_lidar, &fit));
    std::printf("twist %.1f,%.1f,%.1f: estimated %.3f,%.3f,%.3f (speed sigma %.3f), position error %.2f mm, rms %.2f mm\n",
                twist.x(), twist.y(), twist.z(), fit.twist.x(), fit.twist.y(), fit.twist.z(),
                std::sqrt(fit.twist_cov(0, 0) + fit.twist_cov(1, 1)),
                1e3 * (fit.T_map_lidar.translation() - T_end.translation()).norm(), 1e3 * fit.rms);
    // Exact scans, but the extractor's centres of a moving scan are a few mm off (measured
    // rms 2.4-12.5 mm, twist within 0.05 m/s and 0.02 rad/s, position 0.8 mm). Margins about 2x.
    EXPECT_LT((fit.twist - twist).head<2>().norm(), 0.1);
    EXPECT_NEAR(fit.twist.z(), twist.z(), 0.05);
    EXPECT_LT((fit.T_map_lidar.translation() - T_end.translation()).norm(), 0.002);
    EXPECT_LT(fit.rms, 0.025);
    // The largest whitened residual, which WindowFix gates: the one residual
    // the fit reports beside chi2, so between the mean's and the sum's root.
    double largest = 0.0;
    const double q[6] = {fit.T_map_lidar.x, fit.T_map_lidar.y, fit.T_map_lidar.theta,
                         fit.twist.x(),     fit.twist.y(),     fit.twist.z()};
    for (const TimedMatch& match : m) {
      Eigen::Vector2d e;
      ScanTwistFullResidual(match, q, t_end, T_vehicle_lidar, &e, nullptr);
      largest = std::max(largest, e.norm());
    }
    EXPECT_NEAR(fit.max_whitened, largest, 1e-9);
    EXPECT_GE(fit.max_whitened, std::sqrt(fit.chi2 / static_cast<double>(m.size())) - 1e-12);
    EXPECT_LE(fit.max_whitened, std::sqrt(fit.chi2) + 1e-12);
  }
}

TEST(ScanTwistTest, RefusesUnobservableInput) {
  std::vector<TimedMatch> same_time = {{{1, 0}, 1.0, {1, 0}}, {{0, 1}, 1.0, {0, 1}}, {{-1, 0}, 1.0, {-1, 0}}};
  ScanTwistResult r;
  std::vector<TimedMatch> no_sigma = same_time;
  for (TimedMatch& x : no_sigma) x.time = 0.99 + 0.01 * (&x - no_sigma.data());
  no_sigma[1].sigma_bearing = 0.0;
  EXPECT_FALSE(EstimateScanYawRate(no_sigma.data(), 3, 1.0, 1.0, 0.0, Eigen::Vector3d::Zero(), Pose2(),
                                   Pose2(), &r));
  EXPECT_FALSE(EstimateScanYawRate(same_time.data(), 3, 1.0, 1.0, 0.0, Eigen::Vector3d::Zero(), Pose2(),
                                   Pose2(), &r));
  EXPECT_FALSE(EstimateScanYawRate(same_time.data(), 2, 1.0, 1.0, 0.0, Eigen::Vector3d::Zero(), Pose2(),
                                   Pose2(), &r));
  ScanTwistFit fit;
  EXPECT_FALSE(EstimateScanTwist(no_sigma.data(), 3, 1.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones(),
                                 Pose2(), Pose2(), &fit));
  EXPECT_FALSE(EstimateScanTwist(same_time.data(), 2, 1.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones(),
                                 Pose2(), Pose2(), &fit));
  EXPECT_FALSE(EstimateScanTwist(same_time.data(), 3, 1.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                 Pose2(), Pose2(), &fit));
}

}  // namespace
}  // namespace reflo
