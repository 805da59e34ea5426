#include "reflo/core/prior_fusion.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

namespace reflo {
namespace {

// Exact range/bearing of map points seen from T_map_lidar.
std::vector<RangeBearing> Observe(const Pose2& T, const std::vector<Eigen::Vector2d>& map) {
  std::vector<RangeBearing> obs;
  for (const auto& p : map) {
    const Eigen::Vector2d q = T.inverse() * p;
    obs.push_back({p, q.norm(), std::atan2(q.y(), q.x())});
  }
  return obs;
}

TEST(PriorFusionTest, AWeakPriorGivesTheObservationsPose) {
  const Pose2 truth(2.0, 1.0, 0.4);
  const auto obs = Observe(truth, {{6, 1}, {3, 5}, {-1, 4}, {2, -3}});
  const std::vector<double> sr(obs.size(), 0.005), sb(obs.size(), 0.001);
  FusionResult f;
  ASSERT_EQ(FusePoseWithPrior(obs.data(), sr.data(), sb.data(), 4, Pose2(2.05, 0.97, 0.41),
                              Eigen::Matrix3d::Identity() * 1e2, GaussNewtonOptions(), &f),
            SolveStatus::kOk);
  EXPECT_NEAR(f.T_map_lidar.x, truth.x, 1e-6);
  EXPECT_NEAR(f.T_map_lidar.y, truth.y, 1e-6);
  EXPECT_NEAR(f.T_map_lidar.theta, truth.theta, 1e-7);
  EXPECT_LT(f.rms, 1e-6);
  EXPECT_LT(f.chi2, 1e-6);
}

TEST(PriorFusionTest, OneReflectorMovesThePriorOnlyWhereItSees) {
  // One reflector straight ahead at 5 m measures the range (x) exactly; the
  // prior, 20 mm off in x and y, keeps y and theta, and its x is pulled to the truth.
  const Pose2 truth(0.0, 0.0, 0.0);
  const auto obs = Observe(truth, {{5, 0}});
  const double sr = 0.002, sb = 1.0;  // a bearing so poor it says nothing
  const Pose2 prior(0.02, 0.02, 0.0);
  const Eigen::Matrix3d P = Eigen::Vector3d(0.02 * 0.02, 0.02 * 0.02, 1e-6).asDiagonal();
  FusionResult f;
  ASSERT_EQ(FusePoseWithPrior(obs.data(), &sr, &sb, 1, prior, P, GaussNewtonOptions(), &f), SolveStatus::kOk);
  // Kalman gain in x: 0.02^2 / (0.02^2 + 0.002^2) = 0.990.
  EXPECT_NEAR(f.T_map_lidar.x, 0.02 * (1.0 - 0.990099), 2e-4);
  EXPECT_NEAR(f.T_map_lidar.y, 0.02, 1e-3);
  EXPECT_NEAR(std::sqrt(f.covariance(0, 0)), 0.002 * 0.02 / std::hypot(0.002, 0.02), 1e-4);
  EXPECT_NEAR(std::sqrt(f.covariance(1, 1)), 0.02, 1e-3);
  // Innovation: (x - prior)^2 / 0.02^2 ~ (0.0198 / 0.02)^2.
  EXPECT_NEAR(f.innovation, 0.98, 0.03);
}

TEST(PriorFusionTest, BadInputIsRefused) {
  const auto obs = Observe(Pose2(), {{5, 0}});
  const double sr = 0.005, sb = 0.001;
  FusionResult f;
  EXPECT_EQ(FusePoseWithPrior(obs.data(), &sr, &sb, 0, Pose2(), Eigen::Matrix3d::Identity(), {}, &f),
            SolveStatus::kTooFewPoints);
  EXPECT_EQ(FusePoseWithPrior(obs.data(), &sr, &sb, 1, Pose2(NAN, 0, 0), Eigen::Matrix3d::Identity(), {}, &f),
            SolveStatus::kNonFinite);
  EXPECT_EQ(FusePoseWithPrior(obs.data(), &sr, &sb, 1, Pose2(), -Eigen::Matrix3d::Identity(), {}, &f),
            SolveStatus::kDegenerate);
}

}  // namespace
}  // namespace reflo
