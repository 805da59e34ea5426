// The localizer end to end on exact synthetic scans (synthetic_scan.h).
#include "reflo/core/localizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>
#include <vector>

#include "reflo/core/motion_model.h"
#include "synthetic_scan.h"

namespace reflo {
namespace {

using testing::HallMap;
using testing::MakeScan;
using testing::SyntheticScanner;

std::unique_ptr<Localizer> MakeLocalizer(const ReflectorMap& map, const LocalizerOptions& options = {},
                                         const Pose2& T_vehicle_lidar = Pose2()) {
  auto l = Localizer::Create(options, map, nullptr, T_vehicle_lidar);
  EXPECT_TRUE(l.ok()) << l.status().message();
  return l.ok() ? std::move(*l) : nullptr;
}

double PosError(const Pose2& a, const Pose2& b) { return (a.translation() - b.translation()).norm(); }

TEST(LocalizerTest, StaticScanLocksAndTracks) {
  const ReflectorMap map = HallMap();
  auto loc = MakeLocalizer(map);
  ASSERT_TRUE(loc);
  SyntheticScanner scanner;
  const Pose2 truth(7.0, 4.0, 0.6);
  for (int i = 0; i < 5; ++i) {
    const Scan scan = MakeScan(scanner, map, truth, Eigen::Vector3d::Zero(), 100.0 + 0.05 * i);
    const LocalizationResult& r = loc->Process(scan);
    ASSERT_TRUE(IsLocalized(r.status))
        << "scan " << i << " status " << int(r.status) << " detected " << r.detected;
    // Exact geometry, no noise: measured < 1 mm; margin 2 mm for the beam quantisation.
    EXPECT_LT(PosError(r.T_map_vehicle, truth), 0.003) << i;
    EXPECT_LT(std::abs(NormalizeAngle(r.T_map_vehicle.theta - truth.theta)), 0.002);
    EXPECT_GE(r.matched, 8);
    EXPECT_EQ(r.stamp, scan.EndTime());
  }
}

TEST(LocalizerTest, MountIsAppliedToOutputs) {
  const ReflectorMap map = HallMap();
  const Pose2 T_vehicle_lidar(0.5, 0.1, 0.2);
  auto loc = MakeLocalizer(map, {}, T_vehicle_lidar);
  ASSERT_TRUE(loc);
  SyntheticScanner scanner;
  scanner.T_vehicle_lidar = T_vehicle_lidar;
  const Pose2 truth(9.0, 3.0, -1.0);
  const LocalizationResult& r = loc->Process(MakeScan(scanner, map, truth, Eigen::Vector3d::Zero(), 5.0));
  ASSERT_TRUE(IsLocalized(r.status));
  EXPECT_LT(PosError(r.T_map_vehicle, truth), 0.003);
  EXPECT_LT(std::abs(NormalizeAngle(r.T_map_vehicle.theta - truth.theta)), 0.002);
}

TEST(LocalizerTest, RotatingVehicleTracksWithDeskew) {
  const ReflectorMap map = HallMap();
  SyntheticScanner scanner;
  const Eigen::Vector3d twist(1.4, 0.0, 1.4);  // the paper's 1.4 rad/s turn
  for (DeskewMode mode : {DeskewMode::kPerBeam, DeskewMode::kOff}) {
    LocalizerOptions options;
    options.motion.deskew = mode;
    auto loc = MakeLocalizer(map, options);
    ASSERT_TRUE(loc);
    loc->SetPose(Pose2(6.0, 3.0, 0.0), 10.0);
    // Wheel odometry tells the motion model the twist from the first scan on.
    for (int k = 0; k <= 100; ++k) loc->AddOdometry(OdomSample{10.0 + 0.01 * k, twist.x(), twist.z()});
    Pose2 T = Pose2(6.0, 3.0, 0.0);
    double max_err = 0.0;
    int localized = 0;
    for (int i = 0; i < 20; ++i) {
      const double t0 = 10.0 + 0.05 * i;
      const Scan scan = MakeScan(scanner, map, T, twist, t0);
      const Pose2 truth = T * ExpSE2(twist, scan.EndTime() - t0);
      const LocalizationResult& r = loc->Process(scan);
      if (i >= 3) {  // after the velocity estimate has converged
        if (IsLocalized(r.status)) ++localized;
        max_err = std::max(max_err, PosError(r.T_map_vehicle, truth));
      }
      T = T * ExpSE2(twist, 0.05);
    }
    std::printf("deskew %s: max error %.2f mm, %d/17 localized\n", ToString(mode), max_err * 1e3, localized);
    if (mode == DeskewMode::kPerBeam) {
      EXPECT_EQ(localized, 17);
      // Measured 1.7 mm with exact scans (beam quantisation); margin to 5 mm.
      EXPECT_LT(max_err, 0.005);
    } else {
      // Without de-skew the scan is smeared by 4 deg: measured 84 mm.
      EXPECT_GT(max_err, 0.02);
    }
  }
}

TEST(LocalizerTest, AFirstFixWhileBackingIsDeskewedWithTheScansOwnTwist) {
  // A vehicle that knows no velocity (its first scan, or its first after a
  // blind stretch) backing at 2 m/s: the reflectors it sees behind it lie on
  // both sides of the scan's seam (beam 0 points backwards), seen 50 ms apart,
  // 0.1 m apart in its motion. The scan's own twist must de-skew it.
  const ReflectorMap map = testing::MakeMap({{-3.0, -1.7}, {-4.2, 1.6}, {-5.5, -1.4}, {-6.5, 1.8}, {-4.8, -2.3},
                                             {-3.5, 2.4}, {-6.0, 0.1}});
  SyntheticScanner scanner;
  const Eigen::Vector3d twist(-2.0, 0.0, 0.0);
  const Pose2 start(0.0, 0.0, 0.02);
  const Scan scan = MakeScan(scanner, map, start, twist, 20.0);
  const Pose2 truth = start * ExpSE2(twist, scan.EndTime() - scan.stamp);
  auto loc = MakeLocalizer(map);
  ASSERT_TRUE(loc);
  const LocalizationResult& r = loc->Process(scan);
  std::printf("first fix backing at 2 m/s: status %d (%s), error %.1f mm, rms %.1f mm, sigma %.1f mm\n",
              static_cast<int>(r.status), ToString(r.reason), 1e3 * PosError(r.T_map_vehicle, truth), 1e3 * r.rms,
              1e3 * std::sqrt(r.covariance(0, 0) + r.covariance(1, 1)));
  ASSERT_EQ(r.matched, 7) << ToString(r.reason);
  // Measured: status 1, 1.1 mm, rms 0.5 mm (without the scan's own twist: tentative, 85 mm off at
  // rms 31 mm, and the next scan not localized). Margin: 5 mm.
  EXPECT_LT(PosError(r.T_map_vehicle, truth), 0.005);
  EXPECT_LT(r.rms, 0.005);
  // The next scan is predicted with that twist: tracked.
  const Pose2 next = start * ExpSE2(twist, 0.05);
  const Scan scan2 = MakeScan(scanner, map, next, twist, 20.05);
  const LocalizationResult& r2 = loc->Process(scan2);
  EXPECT_TRUE(IsLocalized(r2.status)) << ToString(r2.reason);
  EXPECT_LT(PosError(r2.T_map_vehicle, next * ExpSE2(twist, scan2.EndTime() - scan2.stamp)), 0.005);
}

Scan EmptyScan(int n) {
  Scan s;
  s.stamp = 1.0;
  s.angle_min = -kPi;
  s.angle_increment = 2 * kPi / std::max(1, n);
  s.time_increment = 0.05 / std::max(1, n);
  s.ranges.assign(n, 0.0);
  s.intensities.assign(n, 0.0);
  return s;
}

void ExpectSane(const LocalizationResult& r) {
  EXPECT_TRUE(r.T_map_vehicle.allFinite());
  EXPECT_TRUE(std::isfinite(r.stamp));
  EXPECT_TRUE(std::isfinite(r.rms));
}

TEST(LocalizerTest, BadScansNeverCrashOrNaN) {
  const ReflectorMap map = HallMap();
  auto loc = MakeLocalizer(map);
  ASSERT_TRUE(loc);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Scan> bad;
  bad.push_back(EmptyScan(0));     // no beams
  bad.push_back(EmptyScan(1440));  // no returns
  Scan s = EmptyScan(1440);
  s.ranges.assign(1440, 5.0);  // returns, all-zero intensities
  bad.push_back(s);
  s.ranges.assign(1440, nan);  // NaN ranges
  s.intensities.assign(1440, 3000);
  bad.push_back(s);
  bad.push_back(EmptyScan(1));  // a single beam
  s = EmptyScan(1440);
  s.angle_increment = 1e6;  // absurd increment
  bad.push_back(s);
  s.angle_increment = nan;
  bad.push_back(s);
  s = EmptyScan(10);
  s.intensities.resize(3);  // size mismatch
  bad.push_back(s);
  s = EmptyScan(1440);
  s.stamp = nan;  // no clock
  bad.push_back(s);
  for (const Scan& scan : bad) {
    const LocalizationResult& r = loc->Process(scan);
    ExpectSane(r);
    EXPECT_EQ(r.status, NavStatus::kNotLocalized);
  }
  // And while tracking: mismatch with the prediction, then failure after N.
  SyntheticScanner scanner;
  const Pose2 truth(7.0, 4.0, 0.6);
  ASSERT_TRUE(IsLocalized(loc->Process(MakeScan(scanner, map, truth, Eigen::Vector3d::Zero(), 2.0)).status));
  LocalizerOptions defaults;
  for (int i = 0; i < defaults.status.max_consecutive_failures + 2; ++i) {
    Scan e = EmptyScan(1440);
    e.stamp = 2.1 + 0.05 * i;
    const LocalizationResult& r = loc->Process(e);
    ExpectSane(r);
    if (i + 1 < defaults.status.max_consecutive_failures) {
      EXPECT_EQ(r.status, NavStatus::kMismatch) << i;
      EXPECT_LT(PosError(r.T_map_vehicle, truth), 0.01);  // the (static) prediction
    } else {
      EXPECT_EQ(r.status, NavStatus::kFailure) << i;
    }
  }
  // Back in view: global initialization locks again.
  const LocalizationResult& r = loc->Process(MakeScan(scanner, map, truth, Eigen::Vector3d::Zero(), 3.0));
  EXPECT_TRUE(IsLocalized(r.status));
  EXPECT_LT(PosError(r.T_map_vehicle, truth), 0.003);
}

TEST(LocalizerTest, JumpIsRejected) {
  const ReflectorMap map = HallMap();
  auto loc = MakeLocalizer(map);
  ASSERT_TRUE(loc);
  SyntheticScanner scanner;
  ASSERT_TRUE(IsLocalized(
      loc->Process(MakeScan(scanner, map, Pose2(7, 4, 0.6), Eigen::Vector3d::Zero(), 1.0)).status));
  // The map is irregular: a scan from 2 m away cannot be associated at the old pose, or is a jump.
  const LocalizationResult& r =
      loc->Process(MakeScan(scanner, map, Pose2(7.0, 2.0, 0.6), Eigen::Vector3d::Zero(), 1.05));
  EXPECT_EQ(r.status, NavStatus::kMismatch);
  EXPECT_LT(PosError(r.T_map_vehicle, Pose2(7, 4, 0.6)), 0.01);
}

TEST(LocalizerTest, CreateRejectsBadInput) {
  LocalizerOptions options;
  options.matching.gate_sigma = -1;
  auto l = Localizer::Create(options, HallMap(), nullptr, Pose2());
  ASSERT_FALSE(l.ok());
  EXPECT_NE(l.status().message().find("matching.gate_sigma"), std::string::npos);
  ReflectorMap two = testing::MakeMap({{0, 0}, {1, 0}});
  EXPECT_FALSE(Localizer::Create({}, two, nullptr, Pose2()).ok());
  ReflectorMap nan_map = HallMap();
  nan_map.reflectors[3].position.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(Localizer::Create({}, nan_map, nullptr, Pose2()).ok());
  EXPECT_FALSE(
      Localizer::Create({}, HallMap(), nullptr, Pose2(std::numeric_limits<double>::infinity(), 0, 0)).ok());
}

TEST(LocalizerTest, CollinearOnlyMapIsReportedNotGarbage) {
  const ReflectorMap map = testing::MakeMap({{0, 0}, {1.3, 0}, {3.1, 0}, {4.0, 0}, {6.2, 0}});
  auto loc = MakeLocalizer(map);
  ASSERT_TRUE(loc);
  SyntheticScanner scanner;
  const Pose2 truth(2.5, 2.0, 0.3);
  const LocalizationResult& r = loc->Process(MakeScan(scanner, map, truth, Eigen::Vector3d::Zero(), 1.0));
  ExpectSane(r);
  if (IsLocalized(r.status)) {
    EXPECT_EQ(r.geometry, Geometry::kCollinear);
    EXPECT_EQ(r.status, NavStatus::kNormal);
    EXPECT_LT(PosError(r.T_map_vehicle, truth), 0.01);
  }
}

// Tracks `scans` still scans of the map at pose, from stamp 1.0 every 0.05 s;
// false when one is not localized.
bool TrackStill(Localizer* loc, const ReflectorMap& map, const Pose2& pose, int scans) {
  bool all = true;
  for (int i = 0; i < scans; ++i) {
    all &= IsLocalized(
        loc->Process(MakeScan(SyntheticScanner(), map, pose, Eigen::Vector3d::Zero(), 1.0 + 0.05 * i))
            .status);
  }
  return all;
}

TEST(LocalizerTest, RelocalizesInTheSameScanWhenThePredictionIsOff) {
  // Tracked still, then the heading is suddenly 8 deg off the prediction: at
  // 10 m that is 1.4 m, beyond every gate, yet the detections plainly match the
  // map around the predicted position, so the scan is not a miss.
  const ReflectorMap map = HallMap();
  auto loc = MakeLocalizer(map);
  ASSERT_TRUE(loc);
  SyntheticScanner scanner;
  const Pose2 pose(7.0, 4.0, 0.6);
  ASSERT_TRUE(TrackStill(loc.get(), map, pose, 3));
  const Pose2 turned(7.0, 4.0, 0.6 + DegToRad(8.0));
  LocalizerOptions no_reloc;
  no_reloc.tracking.relocalize = false;
  auto plain = MakeLocalizer(map, no_reloc);
  TrackStill(plain.get(), map, pose, 3);
  EXPECT_EQ(plain->Process(MakeScan(scanner, map, turned, Eigen::Vector3d::Zero(), 1.15)).status,
            NavStatus::kMismatch);
  const LocalizationResult& r = loc->Process(MakeScan(scanner, map, turned, Eigen::Vector3d::Zero(), 1.15));
  ASSERT_TRUE(IsLocalized(r.status)) << ToString(r.reason);
  EXPECT_LT(PosError(r.T_map_vehicle, turned), 0.003);
  EXPECT_LT(std::abs(NormalizeAngle(r.T_map_vehicle.theta - turned.theta)), 0.002);
}

TEST(LocalizerTest, TwoReflectorsAreFusedWithAGoodPrediction) {
  // Tracked still on the full hall, then only two reflectors are in view: they
  // cannot fix a pose alone, but with the prediction as a prior they keep the
  // track at status 3 (never 1/2), with a covariance that says so.
  const ReflectorMap map = HallMap();
  auto loc = MakeLocalizer(map);
  ASSERT_TRUE(loc);
  SyntheticScanner scanner;
  const Pose2 pose(7.0, 4.0, 0.6);
  ASSERT_TRUE(TrackStill(loc.get(), map, pose, 4));
  const ReflectorMap two = testing::MakeMap({{8.7, 0.6}, {9.8, 5.7}});
  for (int i = 0; i < 10; ++i) {
    const LocalizationResult& r =
        loc->Process(MakeScan(scanner, two, pose, Eigen::Vector3d::Zero(), 1.2 + 0.05 * i));
    ASSERT_EQ(r.status, NavStatus::kNormal) << i << " " << ToString(r.reason);
    EXPECT_EQ(r.matched, 2);
    EXPECT_TRUE(r.has_covariance);
    // Exact scans: measured < 1 mm; margin 3 mm.
    EXPECT_LT(PosError(r.T_map_vehicle, pose), 0.004) << i;
    EXPECT_GT(r.covariance(0, 0) + r.covariance(1, 1), 0.0);
  }
  LocalizerOptions no_fusion;
  no_fusion.tracking.fuse_weak = false;
  auto plain = MakeLocalizer(map, no_fusion);
  TrackStill(plain.get(), map, pose, 4);
  EXPECT_EQ(plain->Process(MakeScan(scanner, two, pose, Eigen::Vector3d::Zero(), 1.2)).status,
            NavStatus::kMismatch);
}

// Drives along an aisle between two rows of reflectors on a 1 m pitch at
// 2 m/s with odometry that reads `odom_scale` times the true speed: 10 scans
// tracked from a set pose, `blind` scans with no reflector in range, then 20
// scans of the rows again. Returns the results of those last 20 scans as
// (localized, error) pairs.
std::vector<std::pair<bool, double>> DriveAisleWithBlindStretch(double odom_scale, int blind,
                                                                const LocalizerOptions& options) {
  std::vector<Eigen::Vector2d> rows;
  for (int i = -2; i <= 40; ++i) {
    rows.push_back({static_cast<double>(i), 2.5});
    rows.push_back({static_cast<double>(i), -2.5});
  }
  const ReflectorMap map = testing::MakeMap(rows);
  const ReflectorMap nothing = testing::MakeMap({{500.0, 500.0}, {501.0, 500.0}, {500.0, 501.5}});
  auto loc = MakeLocalizer(map, options);
  std::vector<std::pair<bool, double>> after;
  if (!loc) return after;
  SyntheticScanner scanner;
  scanner.background = 10.0;  // m: about 40 reflectors in view, within extraction.max_detections
  const Eigen::Vector3d twist(2.0, 0.0, 0.0);
  const Pose2 start(0.0, 0.0, 0.0);
  const double t0 = 1.0;
  int next_odom = 0;
  const int back = 10 + blind;
  for (int i = 0; i < back + 20; ++i) {
    const double t = t0 + 0.05 * i;
    const Pose2 pose = start * ExpSE2(twist, t - t0);
    const Scan scan = MakeScan(scanner, i < 10 || i >= back ? map : nothing, pose, twist, t);
    for (; t0 - 0.1 + 0.02 * next_odom <= scan.EndTime(); ++next_odom) {
      loc->AddOdometry({t0 - 0.1 + 0.02 * next_odom, odom_scale * twist.x(), 0.0});
    }
    if (i == 0) loc->SetPose(pose, t);
    const LocalizationResult& r = loc->Process(scan);
    const Pose2 truth = start * ExpSE2(twist, r.stamp - t0);
    if (i >= back) after.emplace_back(IsLocalized(r.status), PosError(r.T_map_vehicle, truth));
  }
  return after;
}

TEST(LocalizerTest, LostWithOdometryRelocksAtTheDeadReckonedPose) {
  // Odometry 1 % fast: after 2 s (4 m) blind the dead-reckoned pose is 40 mm
  // ahead; its drift model gives it 0.1 m, well within a sixth of the pitch.
  // Global initialization alone cannot lock on a regular layout (every shift
  // by the pitch fits).
  const std::vector<std::pair<bool, double>> with = DriveAisleWithBlindStretch(1.01, 40, {});
  ASSERT_EQ(with.size(), 20u);
  EXPECT_TRUE(with[0].first);
  for (const auto& [localized, error] : with) {
    EXPECT_TRUE(localized);
    EXPECT_LT(error, 0.01);  // exact scans: measured below 1 mm
  }
  LocalizerOptions off;
  off.tracking.dead_reckoning_max_sigma = 0.0;
  for (const auto& [localized, error] : DriveAisleWithBlindStretch(1.01, 40, off)) EXPECT_FALSE(localized);
}

TEST(LocalizerTest, DeadReckoningNeverLocksOntoTheAliasOfARegularLayout) {
  // Odometry 7 % fast and 5 s (10 m) blind: the dead-reckoned pose is 0.7 m
  // ahead, 2.1 sigmas of its drift model (0.33 m), and so nearer each
  // detection's neighbour on the 1 m pitch than the reflector itself.
  // Associated there, every detection matches and the fix is 1 m off; the
  // alias test refuses it.
  const std::vector<std::pair<bool, double>> after = DriveAisleWithBlindStretch(1.07, 100, {});
  ASSERT_EQ(after.size(), 20u);
  for (const auto& [localized, error] : after) {
    if (localized) {
      EXPECT_LT(error, 0.1);
    }
  }
}

TEST(LocalizerTest, AYawRateTheTrackDidNotPredictIsFoundInTheScan) {
  // Tracked driving straight at 2 m/s, the vehicle is suddenly turning at
  // 1.2 rad/s for a whole scan: predicted with the old yaw rate, the scan is
  // 3.4 deg off and bent by the wrong de-skew. Trying yaw rates (each with its
  // own prediction and de-skew) and the scan's own yaw rate find the pose.
  const ReflectorMap map = HallMap();
  auto loc = MakeLocalizer(map);
  ASSERT_TRUE(loc);
  SyntheticScanner scanner;
  Pose2 pose(5.0, 4.0, 0.2);
  const Eigen::Vector3d straight(2.0, 0.0, 0.0), turning(2.0, 0.0, 1.2);
  double t = 1.0;
  for (int i = 0; i < 6; ++i, t += 0.05) {
    // The first fixes of a moving vehicle are tentative until its velocity is measured.
    const NavStatus status = loc->Process(MakeScan(scanner, map, pose, straight, t)).status;
    if (i >= 3) {
      ASSERT_TRUE(IsLocalized(status)) << i;
    }
    pose = pose * ExpSE2(straight, 0.05);
  }
  const Scan scan = MakeScan(scanner, map, pose, turning, t);
  const Pose2 truth = pose * ExpSE2(turning, scan.EndTime() - scan.stamp);
  const LocalizationResult& r = loc->Process(scan);
  ASSERT_TRUE(IsLocalized(r.status)) << ToString(r.reason);
  // Measured: 4.21 mm, 0.00038 rad (1.66 mm, 0.0019 rad while the scan's own
  // yaw rate had a uniform 5 mm point noise; before the bent first fix was
  // refused: 19 mm, 0.033 rad, at status 2); margin ~1.5x.
  EXPECT_LT(PosError(r.T_map_vehicle, truth), 0.0065);
  EXPECT_LT(std::abs(NormalizeAngle(r.T_map_vehicle.theta - truth.theta)), 0.004);
  std::printf("sudden yaw rate: %.2f mm, %.5f rad\n", 1e3 * PosError(r.T_map_vehicle, truth),
              NormalizeAngle(r.T_map_vehicle.theta - truth.theta));
}

}  // namespace
}  // namespace reflo
