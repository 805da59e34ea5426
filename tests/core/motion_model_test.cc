#include "reflo/core/motion_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace reflo {
namespace {

TEST(MotionModelTest, ExpLogRoundTrip) {
  for (const Eigen::Vector3d& xi : {Eigen::Vector3d(1.0, 0.2, 0.0), Eigen::Vector3d(1.4, 0.0, 1.4),
                                    Eigen::Vector3d(-0.3, 0.5, -2.5), Eigen::Vector3d(0, 0, 1e-9)}) {
    const Eigen::Vector3d back = LogSE2(ExpSE2(xi, 1.0));
    EXPECT_NEAR((back - xi).norm(), 0.0, 1e-12);
  }
  // A quarter circle of radius 1: ends at (1, 1) heading +90 deg.
  const Pose2 T = ExpSE2({kPi / 2, 0.0, kPi / 2}, 1.0);
  EXPECT_NEAR(T.x, 1.0, 1e-12);
  EXPECT_NEAR(T.y, 1.0, 1e-12);
  EXPECT_NEAR(T.theta, kPi / 2, 1e-12);
}

TEST(MotionModelTest, ConstantTwistIsPredictedExactly) {
  MotionOptions o;
  o.prediction = PredictionSource::kPoseHistory;
  MotionModel m(o);
  const Eigen::Vector3d xi(2.0, 0.1, 0.8);
  const Pose2 T0(3.0, -1.0, 0.4);
  for (int k = 0; k < 4; ++k) m.AddPose(10.0 + 0.05 * k, T0 * ExpSE2(xi, 0.05 * k));
  EXPECT_NEAR((m.Twist(10.2) - xi).norm(), 0.0, 1e-9);
  const Pose2 want = T0 * ExpSE2(xi, 0.2);
  const Pose2 got = m.Predict(10.2);
  EXPECT_NEAR(got.x, want.x, 1e-9);
  EXPECT_NEAR(got.y, want.y, 1e-9);
  EXPECT_NEAR(got.theta, want.theta, 1e-9);
}

TEST(MotionModelTest, GapCarriesADecayingVelocityUntilMeasuredAgain) {
  MotionOptions o;  // coast_delay 0.5 s, coast_time_constant 2 s
  MotionModel m(o);
  m.AddPose(1.0, Pose2(0, 0, 0));
  m.AddPose(1.05, Pose2(0.1, 0, 0));  // 2 m/s
  EXPECT_NEAR(m.Twist(1.1).x(), 2.0, 1e-9);
  EXPECT_NEAR(m.Twist(1.55).x(), 2.0, 1e-9);  // held for coast_delay
  EXPECT_NEAR(m.Twist(3.55).x(), 2.0 * std::exp(-1.0), 1e-9);
  m.AddPose(5.0, Pose2(0.2, 0, 0));  // longer than max_history_gap: the velocity is carried, not zeroed
  EXPECT_FALSE(m.HasVelocity(5.05));
  EXPECT_NEAR(m.Twist(5.05).x(), 2.0 * std::exp(-(5.05 - 1.05 - 0.5) / 2.0), 1e-9);
  m.AddPose(5.05, Pose2(0.25, 0, 0));  // two new poses measure it again: 1 m/s
  EXPECT_TRUE(m.HasVelocity(5.1));
  EXPECT_NEAR(m.Twist(5.1).x(), 1.0, 1e-9);
  m.Reset();  // a plain reset forgets it
  m.AddPose(6.0, Pose2(0.3, 0, 0));
  EXPECT_EQ(m.Twist(6.05).norm(), 0.0);
}

// Poses of a vehicle at 2.6 m/s entering a corner with the yaw rate rising
// 0 -> 1.4 rad/s over 0.3 s, one every 0.05 s, heading noise sigma_theta.
std::vector<std::pair<double, Pose2>> RampPoses(double sigma_theta, unsigned seed) {
  std::vector<std::pair<double, Pose2>> out;
  std::srand(seed);
  Pose2 T(0, 0, 0);
  const double h = 0.001;
  for (int k = 0; k <= 400; ++k) {
    const double t = k * h;
    const double omega = std::clamp((t - 0.1) / 0.3, 0.0, 1.0) * 1.4;
    if (k % 50 == 0) {
      const double n = sigma_theta * ((std::rand() / double(RAND_MAX)) * 2.0 - 1.0) * std::sqrt(3.0);
      out.push_back({t, Pose2(T.x, T.y, T.theta + n)});
    }
    T = T * ExpSE2({2.6, 0.0, omega}, h);
  }
  return out;
}

TEST(MotionModelTest, YawRampIsPredictedWithItsAcceleration) {
  // The truth at 0.35 s (inside the ramp) against predictions from the poses up to 0.30 s.
  const auto exact = RampPoses(0.0, 1);
  MotionOptions o;
  o.prediction = PredictionSource::kPoseHistory;
  o.min_yaw_accel = 1e9;  // the paper's constant velocity, for comparison
  MotionModel cv(o);
  MotionModel ca{MotionOptions()};
  for (int k = 0; k <= 6; ++k) {
    cv.AddPose(exact[k].first, exact[k].second);
    ca.AddPose(exact[k].first, exact[k].second);
  }
  const Pose2& truth = exact[7].second;
  const double err_cv = std::abs(NormalizeAngle(cv.Predict(exact[7].first).theta - truth.theta));
  const double err_ca = std::abs(NormalizeAngle(ca.Predict(exact[7].first).theta - truth.theta));
  // Measured: constant velocity 0.0175 rad, with the fitted acceleration 0.0018 rad
  // (the fit lags the ramp's start); margins about 1.7x either way.
  EXPECT_GT(err_cv, 0.010);
  EXPECT_LT(err_ca, 0.003);
  // The window straddles the ramp's start, so the line fit is 4.19 (measured), not 4.67.
  EXPECT_NEAR(ca.yaw_accel(), 1.4 / 0.3, 0.7);
  std::printf("ramp: constant velocity %.5f rad, with acceleration %.5f rad, yaw accel %.3f\n", err_cv,
              err_ca, ca.yaw_accel());
  EXPECT_EQ(cv.yaw_accel(), 0.0);
  // Its noise grows with the measured acceleration and with the time since the last pose.
  EXPECT_GT(ca.Noise(exact[7].first).sigma_theta, cv.Noise(exact[7].first).sigma_theta);
  EXPECT_GT(ca.Noise(exact[7].first + 0.2).sigma_theta, 4.0 * ca.Noise(exact[7].first).sigma_theta);
}

TEST(MotionModelTest, NoisyStraightDriveFitsNoAcceleration) {
  // Constant speed, heading noise 0.3 mrad, positions noisy by 1.5 mm: the fit
  // must not invent accelerations, so straights predict as the paper does.
  std::srand(7);
  auto noise = [](double s) { return s * ((std::rand() / double(RAND_MAX)) * 2.0 - 1.0) * std::sqrt(3.0); };
  int with_accel = 0;
  for (int trial = 0; trial < 200; ++trial) {
    MotionModel m;
    for (int k = 0; k < 8; ++k) {
      m.AddPose(0.05 * k, Pose2(1.4 * 0.05 * k + noise(0.0015), noise(0.0015), noise(0.0003)));
    }
    if (m.yaw_accel() != 0.0 || m.accel() != 0.0) ++with_accel;
  }
  // Measured: 0 of 200 trials (significance 3 sigma, floors 0.5 rad/s^2 and 0.3 m/s^2); margin 4.
  EXPECT_LE(with_accel, 4);
}

TEST(MotionModelTest, OdometryIsIntegratedAndPreferred) {
  MotionModel m;  // default: odometry when it covers the interval
  m.AddPose(1.0, Pose2(0, 0, 0));
  for (int k = 0; k <= 20; ++k) m.AddOdometry(OdomSample{1.0 + 0.01 * k, 1.0, 0.5});
  const Pose2 want = ExpSE2({1.0, 0.0, 0.5}, 0.1);
  const Pose2 got = m.Predict(1.1);
  EXPECT_NEAR(got.x, want.x, 1e-9);
  EXPECT_NEAR(got.y, want.y, 1e-9);
  EXPECT_NEAR(got.theta, want.theta, 1e-9);
  EXPECT_NEAR(m.Twist(1.1).z(), 0.5, 1e-12);
  // Bad samples are ignored.
  m.AddOdometry(OdomSample{NAN, 1.0, 1.0});
  m.AddOdometry(OdomSample{0.5, 9.0, 9.0});  // out of order
  EXPECT_NEAR(m.Twist(1.1).z(), 0.5, 1e-12);
}

TEST(MotionModelTest, OdometryDriftGrowsWithDistanceAndTurnNotTime) {
  MotionOptions o;
  o.odom_scale_sigma = 0.02;
  o.odom_yaw_per_metre = 0.002;
  o.odom_yaw_scale_sigma = 0.05;
  MotionModel m(o);
  m.AddPose(1.0, Pose2(0, 0, 0));
  // 1 s standing, then 10 s at 2 m/s while turning at 0.1 rad/s: 20 m, 1 rad.
  for (int k = 0; k < 100; ++k) m.AddOdometry(OdomSample{1.0 + 0.01 * k, 0.0, 0.0});
  for (int k = 0; k <= 1000; ++k) m.AddOdometry(OdomSample{2.0 + 0.01 * k, 2.0, 0.1});
  const PredictionNoise standing = m.OdometryDrift(2.0);
  EXPECT_EQ(standing.sigma_xy, 0.0);
  EXPECT_EQ(standing.sigma_theta, 0.0);
  const PredictionNoise n = m.OdometryDrift(12.0);
  const double theta = 0.002 * 20.0 + 0.05 * 1.0;
  EXPECT_NEAR(n.sigma_theta, theta, 1e-9);
  EXPECT_NEAR(n.sigma_xy, 0.02 * 20.0 + 0.5 * 20.0 * theta, 1e-9);
  // The 10 s drive is still integrated from the last pose (the buffer holds it).
  EXPECT_NEAR(m.Predict(12.0).theta, 1.0, 1e-9);
  // Without odometry over the interval there is no drift to report.
  EXPECT_EQ(m.OdometryDrift(20.0).sigma_xy, 0.0);
}

TEST(MotionModelTest, DeskewOnRotatingVehicle) {
  // A point fixed in the map, seen 0.05 s before the scan end from a vehicle
  // turning at 1.4 rad/s with the LiDAR 0.5 m ahead: de-skew must move it to
  // where the LiDAR at the scan end sees it.
  const Pose2 T_vehicle_lidar(0.5, 0.0, 0.0);
  const Eigen::Vector3d xi(1.4, 0.0, 1.4);
  const Pose2 T_map_vehicle_end(2.0, 1.0, 0.3);
  const Pose2 T_map_vehicle_beam = T_map_vehicle_end * ExpSE2(xi, -0.05);
  const Eigen::Vector2d p_map(8.0, 4.0);
  const Eigen::Vector2d p_beam = (T_map_vehicle_beam * T_vehicle_lidar).inverse() * p_map;
  const Eigen::Vector2d want = (T_map_vehicle_end * T_vehicle_lidar).inverse() * p_map;
  const Eigen::Vector2d got = DeskewToEnd(p_beam, 0.95, 1.0, xi, T_vehicle_lidar);
  EXPECT_NEAR((got - want).norm(), 0.0, 1e-12);
  EXPECT_GT((p_beam - want).norm(), 0.3);  // the skew is real: 4 deg at ~7 m
}

TEST(MotionModelTest, DeskewYawRateDerivativeMatchesNumeric) {
  // Turning (the sin/th branch), nearly straight (the series branch) and a
  // mounted, yawed LiDAR; central differences are good to ~1e-9 here.
  const Pose2 T_vehicle_lidar(0.3, 0.05, 0.02);
  const Eigen::Vector2d p(-9.0, 1.5);
  for (double omega : {1.4, -0.7, 1e-8, 0.0}) {
    const Eigen::Vector3d xi(2.0, 0.1, omega);
    Eigen::Vector2d d;
    const Eigen::Vector2d base = DeskewToEnd(p, 9.955, 10.0, xi, T_vehicle_lidar, &d);
    EXPECT_EQ(base, DeskewToEnd(p, 9.955, 10.0, xi, T_vehicle_lidar)) << "the point must not change";
    const Eigen::Vector3d h(0.0, 0.0, 1e-6);
    const Eigen::Vector2d numeric = (DeskewToEnd(p, 9.955, 10.0, xi + h, T_vehicle_lidar) -
                                     DeskewToEnd(p, 9.955, 10.0, xi - h, T_vehicle_lidar)) /
                                    (2.0 * h.z());
    EXPECT_LT((d - numeric).norm(), 1e-7) << omega;
    EXPECT_GT(d.norm(), 0.3) << omega;  // 9 m away, 45 ms: the yaw rate matters
  }
}

}  // namespace
}  // namespace reflo
