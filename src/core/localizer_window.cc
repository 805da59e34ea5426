// A fix from the last few refused initialization scans solved together
// (LocalizerImpl::WindowFix): re-acquisition on far reflectors in a narrow
// cone, where no single scan is certain enough to report.
#include <algorithm>
#include <cmath>

#include "localizer_impl.h"

namespace reflo::internal {

void LocalizerImpl::AddToWindow(double stamp, const Pose2& T_init_lidar) {
  if (options_.tracking.window_scans == 0) return;
  // AddInitCandidate has just run: one candidate means it started afresh.
  if (num_candidates_ <= 1) ClearWindow();
  matcher_.AssociateWithSigma(points_, T_init_lidar, options_.matching.prediction_sigma_xy,
                              options_.matching.prediction_sigma_theta, &matches_);
  BuildTimedMatches(kAveragedRangeRadii);
  const int n = std::min(static_cast<int>(timed_.size()), kMaxWindowMatches);
  while (window_scans_ > 0 && (window_scans_ >= options_.tracking.window_scans ||
                               static_cast<int>(window_.size()) + n > kMaxWindowMatches)) {
    window_.erase(window_.begin(), window_.begin() + window_counts_[0]);
    std::rotate(window_counts_.begin(), window_counts_.begin() + 1, window_counts_.end());
    std::rotate(window_stamps_.begin(), window_stamps_.begin() + 1, window_stamps_.end());
    --window_scans_;
  }
  window_.insert(window_.end(), timed_.begin(), timed_.begin() + n);
  window_counts_[window_scans_] = n;
  window_stamps_[window_scans_] = stamp;
  ++window_scans_;
}

bool LocalizerImpl::WindowFix(double stamp, const Pose2& T_guess_lidar, Pose2* T_map_vehicle,
                              Eigen::Matrix3d* cov_vehicle, Eigen::Vector3d* twist, double* rms) {
  if (options_.tracking.window_scans == 0 || window_scans_ < kMinWindowScans ||
      stamp - window_stamps_[0] < kMinCandidateSpan)
    return false;
  const int count = static_cast<int>(window_.size());
  const MotionOptions& mo = options_.motion;
  TwistPrior prior;
  if (!CandidateTwist(stamp, &prior)) {
    prior.twist.setZero();
    prior.sigma = WeakTwistSigma();
  }
  ScanTwistFit fit;
  if (!EstimateScanTwist(window_.data(), count, stamp, prior.twist, prior.sigma, T_guess_lidar,
                         T_vehicle_lidar_, &fit)) {
    return false;
  }
  if (!(fit.twist.head<2>().norm() <= mo.max_speed) || !(std::abs(fit.twist.z()) <= mo.max_yaw_rate))
    return false;
  // Every match must agree with the one motion: a hypothesis that changed
  // its association within the window does not.
  Eigen::Vector2d e;
  double q[6] = {fit.T_map_lidar.x, fit.T_map_lidar.y, fit.T_map_lidar.theta,
                 fit.twist.x(),     fit.twist.y(),     fit.twist.z()};
  for (const TimedMatch& m : window_) {
    ScanTwistFullResidual(m, q, stamp, T_vehicle_lidar_, &e, nullptr);
    if (!(e.norm() <= options_.tracking.fuse_max_residual)) return false;
  }
  const int dof = 2 * count - 6;
  const double scale2 = dof > 0 ? std::max(1.0, fit.chi2 / dof) : 1.0;
  const Eigen::Matrix3d cov_lidar = fit.pose_cov * scale2;
  const double sigma = std::sqrt(std::max(0.0, cov_lidar(0, 0) + cov_lidar(1, 1)));
  if (!(sigma <= options_.status.max_position_sigma) ||
      !(std::sqrt(std::max(0.0, cov_lidar(2, 2))) <= options_.tracking.fuse_max_heading_sigma)) {
    return false;
  }
  *T_map_vehicle = fit.T_map_lidar * T_lidar_vehicle_;
  *cov_vehicle = TransformCovariance(cov_lidar, fit.T_map_lidar, T_lidar_vehicle_);
  *twist = fit.twist;
  *rms = fit.rms;
  return true;
}

}  // namespace reflo::internal
