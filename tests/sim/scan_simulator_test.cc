#include "reflo/sim/scan_simulator.h"

#include <cmath>
#include <set>

#include <gtest/gtest.h>

namespace reflo::sim {
namespace {

ScannerModel Exact() {
  ScannerModel m;
  m.range_sigma = 0.0;
  m.intensity_rel_sigma = 0.0;
  m.mixed_pixels = MixedPixels::kOff;
  return m;
}

// A scenario with the given world, a map of its reflectors and a trajectory.
Scenario Custom(World world, std::vector<MotionSegment> segments, const Pose2& start,
                const Pose2& T_vehicle_lidar = Pose2()) {
  Scenario s;
  s.name = "custom";
  s.world = std::move(world);
  s.map.reflectors = s.world.reflectors;
  s.true_mount.T_vehicle_lidar = T_vehicle_lidar;
  s.nominal_mount = s.true_mount;
  s.scanner = Exact();
  s.start_stamp = 0.0;  // exact beam times (at 1.7e9 s a double resolves 0.24 us)
  auto t = SegmentTrajectory::Create(start, std::move(segments));
  EXPECT_TRUE(t.ok());
  s.trajectory = *t;
  return s;
}

Reflector At(int id, const Eigen::Vector2d& p) {
  Reflector r;
  r.id = id;
  r.position = p;
  return r;
}

Segment Wall(double ax, double ay, double bx, double by) {
  Segment s;
  s.a = Eigen::Vector2d(ax, ay);
  s.b = Eigen::Vector2d(bx, by);
  return s;
}

TEST(ScanSimulatorTest, StaticBeamThroughCylinderCentreReturnsDistanceMinusRadius) {
  World w;
  w.reflectors.push_back(At(1, {5.0, 0.0}));
  for (MixedPixels mixed : {MixedPixels::kOff, MixedPixels::kOn}) {
    Scenario s = Custom(w, {{1.0, 0, 0, 0, 0}}, Pose2());
    s.scanner.mixed_pixels = mixed;
    ScanSimulator sim(s, 1);
    Scan scan;
    PoseRecord truth;
    ASSERT_TRUE(sim.Next(&scan, &truth));
    ASSERT_EQ(scan.size(), 1440);
    const int k = 720;  // angle -pi + 720 * 2pi/1440 = 0
    EXPECT_NEAR(scan.BeamAngle(k), 0.0, 1e-12);
    EXPECT_NEAR(scan.ranges[k], 4.96, 1e-9);
    EXPECT_GT(scan.intensities[k], 2000.0);
    EXPECT_EQ(truth.matched, 1);
    EXPECT_FALSE(Scan::IsReturn(scan.ranges[0]));  // nothing else in the world
  }
}

TEST(ScanSimulatorTest, ClockwiseScannerCountsAnglesDownwards) {
  World w;
  const double phi = DegToRad(30.0);
  w.reflectors.push_back(At(1, 6.0 * Eigen::Vector2d(std::cos(phi), std::sin(phi))));
  Scenario s = Custom(w, {{1.0, 0, 0, 0, 0}}, Pose2());
  s.scanner.rotation = Rotation::kClockwise;
  s.scanner.angle_min = kPi;
  ScanSimulator sim(s, 1);
  Scan scan;
  PoseRecord truth;
  ASSERT_TRUE(sim.Next(&scan, &truth));
  EXPECT_LT(scan.angle_increment, 0.0);
  const int k = 600;  // pi - 600 * 0.25 deg = 30 deg
  EXPECT_NEAR(NormalizeAngle(scan.BeamAngle(k)), phi, 1e-12);
  EXPECT_NEAR(scan.ranges[k], 5.96, 1e-9);
}

TEST(ScanSimulatorTest, BeamTimesAndTruthStamps) {
  World w;
  w.reflectors.push_back(At(1, {5.0, 0.0}));
  Scenario s = Custom(w, {{0.5, 1.0, 1.0, 0.2, 0.2}}, Pose2(0.0, 0.0, 0.0));
  s.start_stamp = 1700000000.0;  // realistic epoch: stamps resolve to 0.24 us
  ScanSimulator sim(s, 1);
  Scan scan;
  PoseRecord truth;
  double previous = 0.0;
  int n = 0;
  while (sim.Next(&scan, &truth)) {
    EXPECT_DOUBLE_EQ(scan.time_increment, 1.0 / (20.0 * 1440.0));
    EXPECT_NEAR(scan.angle_increment, 2.0 * kPi / 1440.0, 1e-15);  // counter-clockwise
    EXPECT_DOUBLE_EQ(truth.stamp, scan.EndTime());
    EXPECT_NEAR(truth.stamp, scan.stamp + 1439.0 / (20.0 * 1440.0), 1e-9);
    if (n > 0) {
      EXPECT_NEAR(scan.stamp - previous, 0.05, 1e-6);
    }
    previous = scan.stamp;
    // The truth is the vehicle pose at the last beam's time.
    const Pose2 expect = s.trajectory->PoseAt(truth.stamp - s.start_stamp);
    EXPECT_NEAR(truth.T_map_vehicle.x, expect.x, 1e-6);
    EXPECT_NEAR(truth.T_map_vehicle.theta, expect.theta, 1e-6);
    EXPECT_EQ(truth.status, NavStatus::kExcellent);
    ++n;
  }
  // 0.5 s of trajectory: revolutions whose last beam is within it.
  EXPECT_EQ(n, 10);
  EXPECT_EQ(ScanCount(s), 10);
}

TEST(ScanSimulatorTest, MovingScanOfAWallIsSkewedByTheDistanceTravelled) {
  World w;
  w.walls.push_back(Wall(10.0, -20.0, 10.0, 20.0));
  const double v = 2.0;
  Scenario s = Custom(w, {{1.0, v, v, 0, 0}}, Pose2());
  ScanSimulator sim(s, 1);
  Scan scan;
  PoseRecord truth;
  ASSERT_TRUE(sim.Next(&scan, &truth));
  // Wall point of beam k in the LiDAR frame at its own time: x = 10 - v t_k.
  for (int k1 : {600, 700}) {
    const int k2 = k1 + 100;
    const double x1 = scan.ranges[k1] * std::cos(scan.BeamAngle(k1));
    const double x2 = scan.ranges[k2] * std::cos(scan.BeamAngle(k2));
    EXPECT_NEAR(x1 - x2, v * (scan.BeamTime(k2) - scan.BeamTime(k1)), 1e-9);
    EXPECT_NEAR(x1, 10.0 - v * (scan.BeamTime(k1) - scan.stamp), 1e-9);
  }
  // A static scan of the same wall is flat.
  Scenario still = Custom(w, {{1.0, 0, 0, 0, 0}}, Pose2());
  ScanSimulator sim2(still, 1);
  ASSERT_TRUE(sim2.Next(&scan, &truth));
  for (int k : {600, 700, 800}) EXPECT_NEAR(scan.ranges[k] * std::cos(scan.BeamAngle(k)), 10.0, 1e-9);
}

TEST(ScanSimulatorTest, NoReturnBeyondMaxRange) {
  World far, near;
  far.walls.push_back(Wall(35.0, -5.0, 35.0, 5.0));
  near.walls.push_back(Wall(29.0, -5.0, 29.0, 5.0));
  Scan scan;
  PoseRecord truth;
  Scenario s1 = Custom(far, {{1.0, 0, 0, 0, 0}}, Pose2());
  ScanSimulator sim1(s1, 1);
  ASSERT_TRUE(sim1.Next(&scan, &truth));
  for (int k = 0; k < scan.size(); ++k) ASSERT_FALSE(Scan::IsReturn(scan.ranges[k])) << k;
  Scenario s2 = Custom(near, {{1.0, 0, 0, 0, 0}}, Pose2());
  ScanSimulator sim2(s2, 1);
  ASSERT_TRUE(sim2.Next(&scan, &truth));
  EXPECT_NEAR(scan.ranges[720], 29.0, 1e-9);
  EXPECT_EQ(scan.intensities[0], 0.0);
}

TEST(ScanSimulatorTest, MountOffsetIsAppliedAndTruthIsTheVehiclePose) {
  const Pose2 T_map_vehicle(2.0, 1.0, 0.3);
  const Pose2 T_vehicle_lidar(0.45, -0.08, DegToRad(2.5));
  const Pose2 T_map_lidar = T_map_vehicle * T_vehicle_lidar;
  const int k = 780;
  const double phi = -kPi + k * 2.0 * kPi / 1440.0;
  World w;
  w.reflectors.push_back(At(1, T_map_lidar * Eigen::Vector2d(7.0 * std::cos(phi), 7.0 * std::sin(phi))));
  Scenario s = Custom(w, {{1.0, 0, 0, 0, 0}}, T_map_vehicle, T_vehicle_lidar);
  ScanSimulator sim(s, 1);
  Scan scan;
  PoseRecord truth;
  ASSERT_TRUE(sim.Next(&scan, &truth));
  EXPECT_NEAR(scan.ranges[k], 6.96, 1e-9);
  EXPECT_NEAR(truth.T_map_vehicle.x, 2.0, 1e-12);
  EXPECT_NEAR(truth.T_map_vehicle.y, 1.0, 1e-12);
  EXPECT_NEAR(truth.T_map_vehicle.theta, 0.3, 1e-12);
}

TEST(ScanSimulatorTest, MixedPixelAtCylinderEdge) {
  World w;
  w.reflectors.push_back(At(1, {5.0, 0.041}));  // beam 720 passes 1 mm beside the edge
  w.walls.push_back(Wall(8.0, -5.0, 8.0, 5.0));
  Scenario s = Custom(w, {{1.0, 0, 0, 0, 0}}, Pose2());
  Scan off, on;
  PoseRecord truth;
  ScanSimulator a(s, 1);
  ASSERT_TRUE(a.Next(&off, &truth));
  EXPECT_NEAR(off.ranges[720], 8.0, 1e-9);  // the thin central ray misses the cylinder
  s.scanner.mixed_pixels = MixedPixels::kOn;
  ScanSimulator b(s, 1);
  ASSERT_TRUE(b.Next(&on, &truth));
  // Footprint 8 mm wide at 5 m: 3 mm of it on the cylinder -> a blend.
  EXPECT_GT(on.ranges[720], 5.0);
  EXPECT_LT(on.ranges[720], 8.0);
  double peak = 0.0;
  for (int k = 710; k < 730; ++k) peak = std::max(peak, on.intensities[k]);
  EXPECT_LT(on.intensities[720], 0.5 * peak);
  EXPECT_GT(on.intensities[720], off.intensities[720]);
}

TEST(ScanSimulatorTest, NoiseIsGaussianWithTheConfiguredSigma) {
  World w;
  w.walls.push_back(Wall(6.0, -30.0, 6.0, 30.0));
  Scenario s = Custom(w, {{5.0, 0, 0, 0, 0}}, Pose2());
  s.scanner.range_sigma = 0.005;
  ScanSimulator sim(s, 3);
  Scan scan;
  PoseRecord truth;
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  for (int i = 0; i < 20 && sim.Next(&scan, &truth); ++i) {
    for (int k = 600; k <= 840; ++k) {
      const double e = scan.ranges[k] - 6.0 / std::cos(scan.BeamAngle(k));
      sum += e;
      sum2 += e * e;
      ++n;
    }
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  // n = 4820: the standard error of the mean is 0.07 mm, of the sd about 0.05 mm; margin 4x.
  EXPECT_NEAR(mean, 0.0, 0.0003);
  EXPECT_NEAR(sd, 0.005, 0.0002);
}

TEST(ScanSimulatorTest, SameSeedSameScansOtherSeedDiffers) {
  auto s = MakeScenario("clutter", {});
  ASSERT_TRUE(s.ok()) << s.status().message();
  ScanSimulator a(*s, 42), b(*s, 42), c(*s, 43);
  Scan sa, sb, sc;
  PoseRecord ta, tb, tc;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(a.Next(&sa, &ta) && b.Next(&sb, &tb) && c.Next(&sc, &tc));
    EXPECT_EQ(sa.ranges, sb.ranges);
    EXPECT_EQ(sa.intensities, sb.intensities);
  }
  EXPECT_NE(sa.ranges, sc.ranges);
}

TEST(ScanSimulatorTest, OdometryScaleErrorAndRate) {
  World w;
  w.walls.push_back(Wall(40.0, -5.0, 40.0, 5.0));
  Scenario s = Custom(w, {{1.0, 0, 0, 0, 0}, {2.0, 0.0, 2.0, 0.0, 0.5}}, Pose2());
  s.odometry.v_sigma = 0.0;
  s.odometry.omega_sigma = 0.0;
  s.odometry.v_scale_error = 0.02;
  s.odometry.omega_scale_error = -0.01;
  const auto odom = SimulateOdometry(s, 0.0, 1);
  ASSERT_EQ(odom.size(), 151u);  // 3 s at 50 Hz, both ends
  for (const OdomSample& o : odom) {
    const Eigen::Vector3d v = s.trajectory->BodyVelocityAt(o.stamp - s.start_stamp);
    EXPECT_NEAR(o.v, 1.02 * v.x(), 1e-12);
    EXPECT_NEAR(o.omega, 0.99 * v.z(), 1e-12);
  }
  EXPECT_NEAR(odom[1].stamp - odom[0].stamp, 0.02, 1e-6);
}

}  // namespace
}  // namespace reflo::sim
