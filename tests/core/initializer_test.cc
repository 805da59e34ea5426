#include "reflo/core/initializer.h"

#include <random>

#include <gtest/gtest.h>

#include "synthetic_scan.h"

namespace reflo {
namespace {

std::vector<Eigen::Vector2d> SeenFrom(const ReflectorMap& map, const Pose2& T_map_lidar, double max_range = 30.0) {
  std::vector<Eigen::Vector2d> p;
  const Pose2 T_lidar_map = T_map_lidar.inverse();
  for (const Reflector& r : map.reflectors) {
    const Eigen::Vector2d q = T_lidar_map * r.position;
    if (q.norm() <= max_range) p.push_back(q);
  }
  return p;
}

double Err(const Pose2& a, const Pose2& b) { return (a.translation() - b.translation()).norm(); }

TEST(InitializerTest, LocksOnExactIrregularGeometry) {
  const ReflectorMap map = testing::HallMap();
  Initializer init({}, map, 2.0);
  EXPECT_GT(init.num_pairs(), 0);
  for (const Pose2& truth : {Pose2(7, 4, 0.6), Pose2(2, 8, -2.0), Pose2(15, 2, 3.1)}) {
    const InitResult r = init.Run(SeenFrom(map, truth));
    ASSERT_EQ(r.outcome, InitOutcome::kLocked) << ToString(r.outcome);
    EXPECT_LT(Err(r.T_map_lidar, truth), 1e-6);
    EXPECT_LT(std::abs(NormalizeAngle(r.T_map_lidar.theta - truth.theta)), 1e-6);
    EXPECT_EQ(r.inliers, 12);
  }
}

TEST(InitializerTest, ThreeReflectorsOfThePaperAndClutter) {
  // The paper's first three initialization reflectors; two unmapped bright objects.
  const ReflectorMap map = testing::MakeMap({{-1.744, -0.652}, {1.854, -1.838}, {0.784, 0.676}});
  Initializer init({}, map, 2.0);
  const Pose2 truth(-0.2, 0.1, 0.7);
  std::vector<Eigen::Vector2d> seen = SeenFrom(map, truth);
  seen.push_back({3.0, 2.5});
  seen.push_back({-4.0, 1.0});
  const InitResult r = init.Run(seen);
  ASSERT_EQ(r.outcome, InitOutcome::kLocked);
  EXPECT_EQ(r.inliers, 3);
  EXPECT_LT(Err(r.T_map_lidar, truth), 1e-6);
}

TEST(InitializerTest, TooFewDetections) {
  const ReflectorMap map = testing::HallMap();
  Initializer init({}, map, 2.0);
  std::vector<Eigen::Vector2d> seen = SeenFrom(map, Pose2(7, 4, 0));
  seen.resize(2);
  EXPECT_EQ(init.Run(seen).outcome, InitOutcome::kTooFewDetections);
  EXPECT_EQ(init.Run({}).outcome, InitOutcome::kTooFewDetections);
  // Three points that match nothing in the map.
  EXPECT_EQ(init.Run({{1, 0}, {0, 1.7}, {-2.9, -0.4}}).outcome, InitOutcome::kNoHypothesis);
}

ReflectorMap Lattice(int n, double spacing) {
  std::vector<Eigen::Vector2d> p;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) p.push_back({i * spacing, j * spacing});
  return testing::MakeMap(p);
}

TEST(InitializerTest, SymmetricLayoutIsRefused) {
  // A 4x4 square lattice seen from its centre: rotations by 90 deg explain the scan equally.
  const ReflectorMap map = Lattice(4, 4.0);
  Initializer init({}, map, 2.0);
  const InitResult r = init.Run(SeenFrom(map, Pose2(6.0, 6.0, 0.3)));
  EXPECT_EQ(r.outcome, InitOutcome::kAmbiguous) << r.score << " vs " << r.second_score;
}

TEST(InitializerTest, RegularLayoutRefusesOrIsRight) {
  // A 10x10 lattice with range-limited detections: shifted hypotheses explain
  // the same pattern. Every lock must be right.
  const ReflectorMap map = Lattice(10, 3.0);
  Initializer init({}, map, 2.0);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(1.0, 26.0), ua(-kPi, kPi);
  int locked = 0, refused = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const Pose2 truth(u(rng), u(rng), ua(rng));
    const InitResult r = init.Run(SeenFrom(map, truth, 10.0));
    if (r.outcome == InitOutcome::kLocked) {
      ++locked;
      EXPECT_LT(Err(r.T_map_lidar, truth), 0.01) << trial;
    } else {
      ++refused;
    }
  }
  EXPECT_EQ(locked + refused, 30);
  std::printf("regular lattice: %d locked (all right), %d refused\n", locked, refused);
}

}  // namespace
}  // namespace reflo
