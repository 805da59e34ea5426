#include "reflo/core/prior_fusion.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace reflo {
namespace {

Eigen::Vector3d Difference(const Pose2& a, const Pose2& b) {
  return {a.x - b.x, a.y - b.y, NormalizeAngle(a.theta - b.theta)};
}

}  // namespace

SolveStatus FusePoseWithPrior(const RangeBearing* obs, const double* sigma_range, const double* sigma_bearing,
                              int count, const Pose2& prior, const Eigen::Matrix3d& prior_cov,
                              const GaussNewtonOptions& options, FusionResult* result) {
  if (obs == nullptr || count < 1) return SolveStatus::kTooFewPoints;
  if (!prior.allFinite() || !prior_cov.allFinite()) return SolveStatus::kNonFinite;
  const Eigen::LLT<Eigen::Matrix3d> prior_llt(prior_cov);
  if (prior_llt.info() != Eigen::Success) return SolveStatus::kDegenerate;
  const Eigen::Matrix3d prior_info = prior_llt.solve(Eigen::Matrix3d::Identity());
  GaussNewtonOptions o = options;
  Eigen::Vector2d e;
  Eigen::Matrix<double, 2, 3> J;
  Pose2 T = prior;
  Eigen::Matrix3d H = prior_info;
  for (int it = 0; it <= options.max_iterations; ++it) {
    H = prior_info;
    Eigen::Vector3d g = prior_info * Difference(T, prior);
    for (int i = 0; i < count; ++i) {
      o.sigma_range = sigma_range[i];
      o.sigma_bearing = sigma_bearing[i];
      if (!RangeBearingResidual(obs[i], T, o, &e, &J)) return SolveStatus::kDegenerate;
      if (!e.allFinite()) return SolveStatus::kNonFinite;
      const double w = o.huber_delta > 0.0 && e.norm() > o.huber_delta ? o.huber_delta / e.norm() : 1.0;
      H += w * J.transpose() * J;
      g += w * J.transpose() * e;
    }
    if (it == options.max_iterations) break;  // H at the final estimate, for the covariance
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(H);
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return SolveStatus::kDegenerate;
    const Eigen::Vector3d step = -ldlt.solve(g);
    if (!step.allFinite()) return SolveStatus::kNonFinite;
    T = Pose2(T.x + step(0), T.y + step(1), NormalizeAngle(T.theta + step(2)));
    if (step.cwiseAbs().maxCoeff() < options.step_tolerance) {
      it = options.max_iterations - 1;  // one more pass builds H at T
    }
  }
  const Eigen::Matrix3d cov = H.inverse();
  if (!cov.allFinite() || !T.allFinite()) return SolveStatus::kDegenerate;
  FusionResult r;
  r.T_map_lidar = T;
  r.covariance = 0.5 * (cov + cov.transpose());
  const Eigen::Vector3d d = Difference(T, prior);
  r.innovation = d.dot(prior_info * d);
  const Pose2 T_lidar_map = T.inverse();
  double sum = 0.0;
  for (int i = 0; i < count; ++i) {
    o.sigma_range = sigma_range[i];
    o.sigma_bearing = sigma_bearing[i];
    if (RangeBearingResidual(obs[i], T, o, &e, nullptr)) {
      r.max_residual = std::max(r.max_residual, e.norm());
      r.chi2 += e.squaredNorm();
    }
    const Eigen::Vector2d measured(obs[i].range * std::cos(obs[i].bearing),
                                   obs[i].range * std::sin(obs[i].bearing));
    sum += (measured - T_lidar_map * obs[i].p_map).squaredNorm();
  }
  r.rms = std::sqrt(sum / count);
  *result = r;
  return SolveStatus::kOk;
}

}  // namespace reflo
