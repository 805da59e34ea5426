#include "reflo/core/scan_twist.h"

#include <gtest/gtest.h>

#include <cmath>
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
                                    Pose2(T_end.x, T_end.y, T_end.theta + 0.005), T_vehicle_lidar, 0.005,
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

TEST(ScanTwistTest, RefusesUnobservableInput) {
  std::vector<TimedMatch> same_time = {{{1, 0}, 1.0, {1, 0}}, {{0, 1}, 1.0, {0, 1}}, {{-1, 0}, 1.0, {-1, 0}}};
  ScanTwistResult r;
  EXPECT_FALSE(EstimateScanYawRate(same_time.data(), 3, 1.0, 1.0, 0.0, Eigen::Vector3d::Zero(), Pose2(),
                                   Pose2(), 0.005, &r));
  EXPECT_FALSE(EstimateScanYawRate(same_time.data(), 2, 1.0, 1.0, 0.0, Eigen::Vector3d::Zero(), Pose2(),
                                   Pose2(), 0.005, &r));
}

}  // namespace
}  // namespace reflo
