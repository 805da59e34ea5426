#include "reflo/core/motion_model.h"

#include <cmath>

#include <gtest/gtest.h>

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

TEST(MotionModelTest, GapResetsVelocity) {
  MotionModel m;
  m.AddPose(1.0, Pose2(0, 0, 0));
  m.AddPose(1.05, Pose2(0.1, 0, 0));
  EXPECT_GT(m.Twist(1.1).x(), 1.0);
  m.AddPose(5.0, Pose2(0.2, 0, 0));  // longer than max_history_gap
  EXPECT_EQ(m.Twist(5.05).norm(), 0.0);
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

}  // namespace
}  // namespace reflo
