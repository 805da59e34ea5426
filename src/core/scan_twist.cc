#include "reflo/core/scan_twist.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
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
using Params = Eigen::Matrix<double, kParams, 1>;
using Normal = Eigen::Matrix<double, kParams, kParams>;
// Forward-difference step of the whole twist (m/s and rad/s).
constexpr double kTwistStep = 1e-5;

// A Gauss-Newton step too small to matter (0.01 mm, 1 urad, 1e-4 rad/s or
// m/s, 0.01 rad/s^2): the next linearization is the last, for the covariance.
bool Converged(const double* step, int n) {
  const double limit[6] = {1e-5, 1e-5, 1e-6, 1e-4, n == 5 ? 1e-2 : 1e-4, 1e-4};
  for (int k = 0; k < n; ++k) {
    if (std::abs(step[k]) > limit[k]) return false;
  }
  return true;
}

// The point residual in the LiDAR frame at t_end, e = p_end + R^T (t - p_map),
// whitened along the ray (range) and across it (bearing); d_theta (may be
// null) is de/dtheta before whitening.
// c, s: cos and sin of q[2] (the Jacobian's differences share them).
Eigen::Vector2d Whitened(const TimedMatch& m, const Eigen::Vector2d& p_end, const double* q, double c, double s,
                         Eigen::Matrix2d* W, Eigen::Vector2d* d_theta) {
  const Eigen::Vector2d a(q[0] - m.p_map.x(), q[1] - m.p_map.y());
  const Eigen::Vector2d e = p_end + Eigen::Vector2d(c * a.x() + s * a.y(), -s * a.x() + c * a.y());
  if (d_theta != nullptr) *d_theta = Eigen::Vector2d(-s * a.x() + c * a.y(), -c * a.x() - s * a.y());
  const double r = std::max(p_end.norm(), 1e-3);
  const Eigen::Vector2d u = p_end / r;
  W->row(0) = u.transpose() / m.sigma_range;
  W->row(1) = Eigen::Vector2d(-u.y(), u.x()).transpose() / (r * m.sigma_bearing);
  return *W * e;
}

// The Jacobian of Whitened at q, N parameters: x, y, theta exactly (they move
// the map point only), the motion ones from column 3 on, which bend p_end and
// turn the whitening with it, by forward differences of `p_end_at(q)` (the
// residual is nearly linear in them over a 50 ms scan; central ones cost a
// third of a turning scan's step).
template <int N, typename EndPoint>
void WhitenedJacobian(const TimedMatch& m, const double* q, double c, double s, const Eigen::Matrix2d& W,
                      const Eigen::Vector2d& d_theta, const Eigen::Vector2d& residual, const double* steps,
                      const EndPoint& p_end_at, Eigen::Matrix<double, 2, N>* jacobian) {
  Eigen::Matrix2d Rt;
  Rt << c, s, -s, c;
  jacobian->template leftCols<2>() = W * Rt;
  jacobian->col(2) = W * d_theta;
  Eigen::Matrix2d W_unused;
  for (int k = 3; k < N; ++k) {
    double qp[N];
    for (int j = 0; j < N; ++j) qp[j] = q[j];
    qp[k] += steps[k];
    jacobian->col(k) = (Whitened(m, p_end_at(qp), qp, c, s, &W_unused, nullptr) - residual) / steps[k];
  }
}

}  // namespace

void ScanTwistResidual(const TimedMatch& m, const double* q, double t_end, double t_ref,
                       const Eigen::Vector3d& twist, const Pose2& T_vehicle_lidar, Eigen::Vector2d* residual,
                       Eigen::Matrix<double, 2, 5>* jacobian) {
  // The yaw rate at the middle of the detection's interval: q[3] + q[4] * tau.
  const double tau = 0.5 * (m.time + t_end) - t_ref;
  const Eigen::Vector3d tw(twist.x(), twist.y(), q[3] + q[4] * tau);
  Eigen::Vector2d dp_dyaw_rate;
  const Eigen::Vector2d p_end =
      DeskewToEnd(m.p_lidar, m.time, t_end, tw, T_vehicle_lidar, jacobian ? &dp_dyaw_rate : nullptr);
  Eigen::Matrix2d W;
  Eigen::Vector2d d_theta;
  const double c = std::cos(q[2]), s = std::sin(q[2]);
  *residual = Whitened(m, p_end, q, c, s, &W, &d_theta);
  if (jacobian == nullptr) return;
  Eigen::Matrix2d Rt;
  Rt << c, s, -s, c;
  jacobian->leftCols<2>() = W * Rt;
  jacobian->col(2) = W * d_theta;
  // The yaw rate and acceleration bend p_end, which also turns the whitening
  // (analytic: the forward differences of both were a fifth of a turning scan's step).
  const Eigen::Vector2d a(q[0] - m.p_map.x(), q[1] - m.p_map.y());
  const Eigen::Vector2d e = p_end + Rt * a;  // the residual before whitening
  const double r = std::max(p_end.norm(), 1e-3);
  const Eigen::Vector2d u = p_end / r, n(-u.y(), u.x());
  const Eigen::Matrix2d P = Eigen::Matrix2d::Identity() - u * u.transpose();  // d(u)/d(p_end) * r
  Eigen::Matrix2d J90;
  J90 << 0.0, -1.0, 1.0, 0.0;
  Eigen::Matrix2d D;  // d(residual)/d(p_end)
  D.row(0) = (u.transpose() + e.transpose() * P / r) / m.sigma_range;
  D.row(1) = ((e.transpose() * J90 * P / r + n.transpose()) / r - n.dot(e) * u.transpose() / (r * r)) /
             m.sigma_bearing;
  jacobian->col(3) = D * dp_dyaw_rate;
  jacobian->col(4) = jacobian->col(3) * tau;
}

bool EstimateScanYawRate(const TimedMatch* matches, int count, double t_end, double t_ref, double yaw_accel,
                         const Eigen::Vector3d& twist_guess, const Pose2& T_map_lidar_guess,
                         const Pose2& T_vehicle_lidar, ScanTwistResult* result) {
  const double accel_prior = std::isfinite(yaw_accel) ? yaw_accel : 0.0;
  // The prior's weight in the whitened residuals' units.
  // A fitted acceleration may be stale (a ramp that ended): its prior is as uncertain as it is large.
  const double accel_sigma = std::max(kYawAccelPriorSigma, std::abs(accel_prior));
  const double w_prior = 1.0 / (accel_sigma * accel_sigma);
  if (matches == nullptr || count < 3 || !T_map_lidar_guess.allFinite() || !twist_guess.allFinite()) {
    return false;
  }
  for (int i = 0; i < count; ++i) {
    if (!(matches[i].sigma_range > 0.0) || !(matches[i].sigma_bearing > 0.0)) return false;
  }
  Params q;
  q << T_map_lidar_guess.x, T_map_lidar_guess.y, T_map_lidar_guess.theta, twist_guess.z(), accel_prior;
  Eigen::Vector2d e;
  Eigen::Matrix<double, 2, kParams> J;
  Normal H;
  double chi2 = 0.0;
  bool converged = false;
  for (int it = 0; it <= kIterations; ++it) {
    H.setZero();
    Params g = Params::Zero();
    H(4, 4) = w_prior;
    g(4) = w_prior * (q(4) - accel_prior);
    chi2 = 0.0;
    for (int i = 0; i < count; ++i) {
      ScanTwistResidual(matches[i], q.data(), t_end, t_ref, twist_guess, T_vehicle_lidar, &e, &J);
      H += J.transpose() * J;
      g += J.transpose() * e;
      chi2 += e.squaredNorm();
    }
    if (it == kIterations || converged) break;
    const Eigen::LDLT<Normal> ldlt(H);
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return false;
    const Params step = -ldlt.solve(g);
    if (!step.allFinite()) return false;
    q += step;
    converged = Converged(step.data(), kParams);
  }
  const Normal cov = H.inverse();
  if (!cov.allFinite() || !(cov(3, 3) > 0.0) || !q.allFinite()) return false;
  result->T_map_lidar = Pose2(q(0), q(1), NormalizeAngle(q(2)));
  result->yaw_rate = q(3);
  result->sigma_yaw_rate = std::sqrt(cov(3, 3));
  result->yaw_accel = q(4);
  result->chi2 = chi2;
  return true;
}

void ScanTwistFullResidual(const TimedMatch& m, const double* q, double t_end, const Pose2& T_vehicle_lidar,
                           Eigen::Vector2d* residual, Eigen::Matrix<double, 2, 6>* jacobian) {
  const Eigen::Vector3d twist(q[3], q[4], q[5]);
  const Eigen::Vector2d p_end = DeskewToEnd(m.p_lidar, m.time, t_end, twist, T_vehicle_lidar);
  Eigen::Matrix2d W;
  Eigen::Vector2d d_theta;
  const double c = std::cos(q[2]), s = std::sin(q[2]);
  *residual = Whitened(m, p_end, q, c, s, &W, &d_theta);
  if (jacobian == nullptr) return;
  const double steps[6] = {0.0, 0.0, 0.0, kTwistStep, kTwistStep, kTwistStep};
  WhitenedJacobian<6>(m, q, c, s, W, d_theta, *residual, steps, [&](const double* qp) {
    return DeskewToEnd(m.p_lidar, m.time, t_end, Eigen::Vector3d(qp[3], qp[4], qp[5]), T_vehicle_lidar);
  }, jacobian);
}

bool EstimateScanTwist(const TimedMatch* matches, int count, double t_end, const Eigen::Vector3d& twist_prior,
                       const Eigen::Vector3d& prior_sigma, const Pose2& T_map_lidar_guess,
                       const Pose2& T_vehicle_lidar, ScanTwistFit* fit) {
  using Params6 = Eigen::Matrix<double, 6, 1>;
  using Normal6 = Eigen::Matrix<double, 6, 6>;
  if (matches == nullptr || count < 3 || !T_map_lidar_guess.allFinite() || !twist_prior.allFinite() ||
      !(prior_sigma.array() > 0.0).all() || !prior_sigma.allFinite()) {
    return false;
  }
  for (int i = 0; i < count; ++i) {
    if (!(matches[i].sigma_range > 0.0) || !(matches[i].sigma_bearing > 0.0)) return false;
  }
  const Eigen::Vector3d w_prior = prior_sigma.cwiseInverse().cwiseAbs2();
  Params6 q;
  q << T_map_lidar_guess.x, T_map_lidar_guess.y, T_map_lidar_guess.theta, twist_prior;
  Eigen::Vector2d e;
  Eigen::Matrix<double, 2, 6> J;
  Normal6 H;
  bool converged = false;
  for (int it = 0; it <= kIterations; ++it) {
    H.setZero();
    Params6 g = Params6::Zero();
    for (int k = 0; k < 3; ++k) {
      H(3 + k, 3 + k) = w_prior(k);
      g(3 + k) = w_prior(k) * (q(3 + k) - twist_prior(k));
    }
    for (int i = 0; i < count; ++i) {
      ScanTwistFullResidual(matches[i], q.data(), t_end, T_vehicle_lidar, &e, &J);
      H += J.transpose() * J;
      g += J.transpose() * e;
    }
    if (it == kIterations || converged) break;
    const Eigen::LDLT<Normal6> ldlt(H);
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return false;
    const Params6 step = -ldlt.solve(g);
    if (!step.allFinite()) return false;
    q += step;
    converged = Converged(step.data(), 6);
  }
  const Normal6 cov = H.inverse();
  if (!cov.allFinite() || !q.allFinite()) return false;
  fit->T_map_lidar = Pose2(q(0), q(1), NormalizeAngle(q(2)));
  fit->twist = q.tail<3>();
  fit->twist_cov = cov.bottomRightCorner<3, 3>();
  fit->pose_cov = cov.topLeftCorner<3, 3>();
  double sq = 0.0;
  fit->chi2 = 0.0;
  fit->max_whitened = 0.0;
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector2d p_end = DeskewToEnd(matches[i].p_lidar, matches[i].time, t_end, fit->twist,
                                              T_vehicle_lidar);
    sq += (fit->T_map_lidar * p_end - matches[i].p_map).squaredNorm();
    ScanTwistFullResidual(matches[i], q.data(), t_end, T_vehicle_lidar, &e, nullptr);
    fit->chi2 += e.squaredNorm();
    fit->max_whitened = std::max(fit->max_whitened, e.norm());
  }
  fit->rms = std::sqrt(sq / count);
  return true;
}

}  // namespace reflo
