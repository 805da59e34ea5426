#include "reflo/eval/evaluate.h"

#include <gtest/gtest.h>

#include <cmath>

namespace reflo {
namespace {

PoseRecord Row(double stamp, double x, double y, double theta, NavStatus status = NavStatus::kGood) {
  PoseRecord r;
  r.stamp = stamp;
  r.T_map_vehicle = Pose2(x, y, theta);
  r.status = status;
  return r;
}

TEST(EvaluatePoses, PerfectPosesGiveZeroError) {
  std::vector<PoseRecord> truth;
  for (int i = 0; i < 50; ++i) truth.push_back(Row(100.0 + 0.05 * i, 0.3 * i, -0.1 * i, 0.13 * i));
  const PoseErrorStats st = EvaluatePoses(truth, truth);
  EXPECT_EQ(st.scans, 50);
  EXPECT_EQ(st.with_truth, 50);
  EXPECT_EQ(st.without_truth, 0);
  EXPECT_EQ(st.localized, 50);
  EXPECT_EQ(st.evaluated, 50);
  EXPECT_EQ(st.localized_share, 1.0);
  EXPECT_EQ(st.position_max, 0.0);
  EXPECT_EQ(st.position_rms, 0.0);
  EXPECT_EQ(st.heading_max, 0.0);
  EXPECT_EQ(st.false_confidence, 0);
}

TEST(EvaluatePoses, HandComputedStatistics) {
  // Errors 3-4-5 triangles and friends: 0.005, 0.010, 0.0, 0.200 m.
  const std::vector<PoseRecord> truth = {Row(1.0, 0, 0, 0), Row(2.0, 0, 0, 0), Row(3.0, 0, 0, 0),
                                         Row(4.0, 0, 0, 0), Row(5.0, 0, 0, 0), Row(6.0, 0, 0, 0),
                                         Row(7.0, 0, 0, 0)};
  const std::vector<PoseRecord> poses = {
      Row(1.0, 0.003, 0.004, 0.01, NavStatus::kExcellent),
      Row(2.00005, -0.006, 0.008, -0.02, NavStatus::kGood),  // within the 0.1 ms tolerance
      Row(3.0, 0.0, 0.0, 0.0, NavStatus::kNormal),
      Row(4.0, 0.0, -0.2, 0.0, NavStatus::kGood),     // false confidence
      Row(5.0, 9.0, 9.0, 0.0, NavStatus::kMismatch),  // not in the error stats
      Row(6.0, 9.0, 9.0, 0.0, NavStatus::kFailure),
      Row(7.0, 9.0, 9.0, 0.0, NavStatus::kNotLocalized),
  };
  const PoseErrorStats st = EvaluatePoses(poses, truth);
  EXPECT_EQ(st.scans, 7);
  EXPECT_EQ(st.with_truth, 7);
  EXPECT_EQ(st.localized, 4);
  EXPECT_EQ(st.failures, 2);
  EXPECT_EQ(st.not_localized, 1);
  EXPECT_DOUBLE_EQ(st.localized_share, 4.0 / 7.0);
  EXPECT_EQ(st.evaluated, 4);
  EXPECT_NEAR(st.position_mean, (0.005 + 0.010 + 0.0 + 0.2) / 4, 1e-12);
  EXPECT_NEAR(st.position_rms, std::sqrt((0.005 * 0.005 + 0.01 * 0.01 + 0.04) / 4), 1e-12);
  EXPECT_NEAR(st.position_max, 0.2, 1e-12);
  EXPECT_NEAR(st.position_p95, 0.2, 1e-12);  // nearest rank: ceil(0.95*4) = 4th of 4
  EXPECT_EQ(st.worst_stamp, 4.0);
  EXPECT_NEAR(st.heading_mean, (0.01 + 0.02) / 4, 1e-12);
  EXPECT_NEAR(st.heading_max, 0.02, 1e-12);
  EXPECT_NEAR(st.x_mean_abs, 0.009 / 4, 1e-12);
  EXPECT_NEAR(st.x_max_abs, 0.006, 1e-12);
  EXPECT_NEAR(st.y_mean_abs, 0.212 / 4, 1e-12);
  EXPECT_NEAR(st.y_max_abs, 0.2, 1e-12);
  EXPECT_EQ(st.false_confidence, 1);

  EvaluateOptions strict;
  strict.false_confidence_threshold = 0.007;
  EXPECT_EQ(EvaluatePoses(poses, truth, strict).false_confidence, 2);
}

TEST(EvaluatePoses, PercentileIsNearestRank) {
  std::vector<PoseRecord> truth, poses;
  for (int i = 0; i < 100; ++i) {
    truth.push_back(Row(i, 0, 0, 0));
    poses.push_back(Row(i, 0.001 * (i + 1), 0, 0));  // errors 1..100 mm
  }
  const PoseErrorStats st = EvaluatePoses(poses, truth);
  EXPECT_NEAR(st.position_p95, 0.095, 1e-12);
  EXPECT_NEAR(st.position_max, 0.100, 1e-12);
  EXPECT_NEAR(st.position_mean, 0.0505, 1e-12);
}

TEST(EvaluatePoses, HeadingErrorIsWrapped) {
  const PoseErrorStats st = EvaluatePoses({Row(1.0, 0, 0, kPi - 0.01)}, {Row(1.0, 0, 0, -kPi + 0.01)});
  EXPECT_NEAR(st.heading_max, 0.02, 1e-12);
}

TEST(EvaluatePoses, RowsWithoutTruthAreCounted) {
  const std::vector<PoseRecord> truth = {Row(1.0, 0, 0, 0), Row(3.0, 0, 0, 0)};
  const std::vector<PoseRecord> poses = {Row(0.5, 5, 5, 0), Row(1.0, 0, 0, 0), Row(1.0002, 5, 5, 0),
                                         Row(2.0, 5, 5, 0), Row(3.0, 0, 0, 0), Row(4.0, 5, 5, 0)};
  const PoseErrorStats st = EvaluatePoses(poses, truth);
  EXPECT_EQ(st.scans, 6);
  EXPECT_EQ(st.with_truth, 2);
  EXPECT_EQ(st.without_truth, 4);
  EXPECT_EQ(st.truth_rows, 2);
  EXPECT_EQ(st.position_max, 0.0);  // the unmatched rows' large errors are not invented
}

TEST(EvaluatePoses, EmptyInputs) {
  const PoseErrorStats st = EvaluatePoses({}, {});
  EXPECT_EQ(st.scans, 0);
  EXPECT_EQ(st.localized_share, 0.0);
  EXPECT_EQ(st.evaluated, 0);
  const PoseErrorStats none = EvaluatePoses({Row(1, 0, 0, 0, NavStatus::kNotLocalized)}, {Row(1, 0, 0, 0)});
  EXPECT_EQ(none.evaluated, 0);
  EXPECT_EQ(none.position_mean, 0.0);
}

TEST(EvaluateOptions, Validate) {
  EXPECT_TRUE(EvaluateOptions().Validate().ok());
  EvaluateOptions o;
  o.stamp_tolerance = -1;
  EXPECT_EQ(o.Validate().code(), StatusCode::kInvalidInput);
  o = EvaluateOptions();
  o.false_confidence_threshold = 0;
  EXPECT_EQ(o.Validate().code(), StatusCode::kInvalidInput);
}

ReflectorMap MakeMap(std::vector<std::pair<int, Eigen::Vector2d>> rows) {
  ReflectorMap m;
  for (const auto& [id, p] : rows) m.reflectors.push_back({id, p, 0.04, false});
  return m;
}

TEST(CompareMaps, ByIdWithMissingAndExtra) {
  const ReflectorMap truth = MakeMap({{1, {0, 0}}, {2, {10, 0}}, {3, {0, 10}}, {4, {5, 5}}});
  const ReflectorMap estimate = MakeMap({{3, {0.003, 10.004}}, {1, {0, 0}}, {2, {10.01, 0}}, {9, {1, 1}}});
  const MapErrorStats st = CompareMaps(estimate, truth);
  EXPECT_EQ(st.matched, 3);
  EXPECT_NEAR(st.max, 0.01, 1e-12);
  EXPECT_EQ(st.worst_id, 2);
  EXPECT_NEAR(st.mean, 0.015 / 3, 1e-12);
  EXPECT_NEAR(st.rms, std::sqrt((0.005 * 0.005 + 0.01 * 0.01) / 3), 1e-12);
  EXPECT_EQ(st.missing_in_estimate, std::vector<int>{4});
  EXPECT_EQ(st.extra_in_estimate, std::vector<int>{9});
  const MapErrorStats same = CompareMaps(truth, truth);
  EXPECT_EQ(same.rms, 0.0);
  EXPECT_TRUE(same.missing_in_estimate.empty());
}

TEST(CompareMaps, AlignedRmsRemovesOnlyARigidMotion) {
  const ReflectorMap truth = MakeMap({{1, {0, 0}}, {2, {10, 0}}, {3, {0, 10}}, {4, {5, 5}}});
  // The whole map rotated by 0.01 rad and shifted by (0.02, -0.03): a frame
  // error only, so the shape error is zero while the plain RMS is not.
  const Pose2 T(0.02, -0.03, 0.01);
  ReflectorMap moved = truth;
  for (Reflector& r : moved.reflectors) r.position = T * r.position;
  const MapErrorStats rigid = CompareMaps(moved, truth);
  EXPECT_GT(rigid.rms, 0.03);
  EXPECT_NEAR(rigid.rms_aligned, 0.0, 1e-12);
  // One reflector 20 mm off on top of the rigid motion: a real shape error.
  // The best fit absorbs part of it; 8.594 mm remains (worked out with numpy
  // for these four points), below the offset's own RMS of 10 mm.
  moved.reflectors[3].position += Eigen::Vector2d(0.02, 0.0);
  const MapErrorStats bent = CompareMaps(moved, truth);
  EXPECT_NEAR(bent.rms_aligned, 0.008594, 2e-6);
  // Fewer than two matches: no alignment.
  EXPECT_EQ(CompareMaps(MakeMap({{1, {1, 1}}}), truth).rms_aligned, 0.0);
}

TEST(CompareMounts, SignedErrorsWrappedYawAndSigmas) {
  Mount truth, estimate;
  truth.T_vehicle_lidar = Pose2(0.5, 0.0, kPi - 0.001);
  estimate.T_vehicle_lidar = Pose2(0.503, -0.004, -kPi + 0.001);
  estimate.has_sigma = true;
  estimate.sigma = Eigen::Vector3d(0.001, 0.002, 0.001);
  const MountErrorStats st = CompareMounts(estimate, truth);
  EXPECT_NEAR(st.dx, 0.003, 1e-12);
  EXPECT_NEAR(st.dy, -0.004, 1e-12);
  EXPECT_NEAR(st.dyaw, 0.002, 1e-12);
  EXPECT_NEAR(st.position, 0.005, 1e-12);
  ASSERT_TRUE(st.has_sigma);
  EXPECT_NEAR(st.x_sigmas, 3.0, 1e-9);
  EXPECT_NEAR(st.y_sigmas, 2.0, 1e-9);
  EXPECT_NEAR(st.yaw_sigmas, 2.0, 1e-9);
}

}  // namespace
}  // namespace reflo
