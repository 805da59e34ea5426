#include "reflo/core/scan_twist.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>

#include "reflo/core/motion_model.h"

namespace reflo {
namespace {

// The yaw acceleration is weakly observable within one scan: a prior of this
// 1-sigma about the given value keeps it bounded when the detections bunch
// in time, rad/s^2 (corner ramps reach 4.7).
constexpr double kYawAccelPriorSigma = 0.5;
constexpr int kIterations = 4;
constexpr int kParams = 5;  // x, y, theta (T_map_lidar at t_end), yaw rate at t_ref, yaw acceleration
// Central-difference steps: m, m, rad, rad/s, rad/s^2.
constexpr double kStep[kParams] = {1e-6, 1e-6, 1e-7, 1e-5, 1e-4};
using Params = Eigen::Matrix<double, kParams, 1>;
using Normal = Eigen::Matrix<double, kParams, kParams>;

struct Model {
  double t_end, t_ref;
  Eigen::Vector3d twist;
  Pose2 T_vehicle_lidar;
};

Eigen::Vector2d Residual(const TimedMatch& m, const Params& q, const Model& model) {
  const double t_end = model.t_end;
  const Pose2& T_vehicle_lidar = model.T_vehicle_lidar;
  const Eigen::Vector3d tw(model.twist.x(), model.twist.y(),
                           q(3) + q(4) * (0.5 * (m.time + t_end) - model.t_ref));
  const Eigen::Vector2d p_end = DeskewToEnd(m.p_lidar, m.time, t_end, tw, T_vehicle_lidar);
  return Pose2(q(0), q(1), q(2)) * p_end - m.p_map;
}

}  // namespace

bool EstimateScanYawRate(const TimedMatch* matches, int count, double t_end, double t_ref, double yaw_accel,
                         const Eigen::Vector3d& twist_guess, const Pose2& T_map_lidar_guess,
                         const Pose2& T_vehicle_lidar, double sigma_point, ScanTwistResult* result) {
  const Model model{t_end, t_ref, twist_guess, T_vehicle_lidar};
  const double accel_prior = std::isfinite(yaw_accel) ? yaw_accel : 0.0;
  // The prior's weight in the point residuals' units.
  const double w_prior = (sigma_point / kYawAccelPriorSigma) * (sigma_point / kYawAccelPriorSigma);
  if (matches == nullptr || count < 3 || !(sigma_point > 0.0) || !T_map_lidar_guess.allFinite() ||
      !twist_guess.allFinite()) {
    return false;
  }
  Params q;
  q << T_map_lidar_guess.x, T_map_lidar_guess.y, T_map_lidar_guess.theta, twist_guess.z(), accel_prior;
  Normal H;
  for (int it = 0; it <= kIterations; ++it) {
    H.setZero();
    Params g = Params::Zero();
    H(4, 4) = w_prior;
    g(4) = w_prior * (q(4) - accel_prior);
    for (int i = 0; i < count; ++i) {
      const Eigen::Vector2d e = Residual(matches[i], q, model);
      Eigen::Matrix<double, 2, kParams> J;
      for (int k = 0; k < kParams; ++k) {
        Params qp = q, qm = q;
        qp(k) += kStep[k];
        qm(k) -= kStep[k];
        J.col(k) = (Residual(matches[i], qp, model) - Residual(matches[i], qm, model)) / (2.0 * kStep[k]);
      }
      H += J.transpose() * J;
      g += J.transpose() * e;
    }
    if (it == kIterations) break;
    const Eigen::LDLT<Normal> ldlt(H);
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return false;
    const Params step = -ldlt.solve(g);
    if (!step.allFinite()) return false;
    q += step;
  }
  const Normal cov = H.inverse() * (sigma_point * sigma_point);
  if (!cov.allFinite() || !(cov(3, 3) > 0.0) || !q.allFinite()) return false;
  result->T_map_lidar = Pose2(q(0), q(1), NormalizeAngle(q(2)));
  result->yaw_rate = q(3);
  result->sigma_yaw_rate = std::sqrt(cov(3, 3));
  result->yaw_accel = q(4);
  return true;
}

}  // namespace reflo
