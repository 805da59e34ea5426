// A fix from the last few refused initialization scans solved together
// (LocalizerImpl::WindowFix): re-acquisition on far reflectors in a narrow
// cone, where no single scan is certain enough to report. Ambiguous scans
// held before the window starts join it (JoinHeldScans), and after its fix
// the weak scans that follow join it too (FollowWindow).
#include <algorithm>
#include <cmath>

#include "localizer_impl.h"

namespace reflo::internal {

void LocalizerImpl::AddToWindow(double stamp, const Pose2& T_init_lidar, bool afresh) {
  if (options_.tracking.window_scans == 0) return;
  if (afresh) ClearWindow();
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

void LocalizerImpl::HoldAmbiguous(double stamp) {
  if (options_.tracking.window_scans == 0) return;
  if (num_held_ > 0 && !(stamp - held_[num_held_ - 1].stamp <= kMaxCandidateGap)) num_held_ = 0;
  if (num_held_ == kMaxHeldScans) {
    std::rotate(held_.begin(), held_.begin() + 1, held_.end());  // swaps the vectors: no allocation
    --num_held_;
  }
  HeldScan& h = held_[num_held_++];
  h.stamp = stamp;
  h.detections = detections_;
  h.points = points_;
}

bool LocalizerImpl::JoinHeldScans(double stamp, const Pose2& T_init_lidar) {
  // Newest first, each associated within reach of the pose after it: the
  // pitch-wide ambiguity of the whole map is not there at 0.1-0.3 m.
  std::array<Pose2, kMaxHeldScans> resolved;
  int first = num_held_;
  Pose2 T_next = T_init_lidar;
  double t_next = stamp;
  const MatchOptions& mo = options_.matching;
  for (int i = num_held_ - 1; i >= 0; --i) {
    const double gap = t_next - held_[i].stamp;
    if (!(gap > 0.0) || gap > kMaxCandidateGap) break;
    const double sxy = std::hypot(mo.prediction_sigma_xy, kHeldSpeedSigma * gap);
    const double sth = std::hypot(mo.prediction_sigma_theta, kHeldYawRateSigma * gap);
    matcher_.AssociateWithSigma(held_[i].points, T_next, sxy, sth, &matches_);
    if (static_cast<int>(matches_.size()) < mo.min_matched) break;
    Pose2 T = T_next;
    double rms = 0.0;
    if (!SolvePairs(held_[i].points, &T, &rms) || IsJump(T * T_lidar_vehicle_, T_next * T_lidar_vehicle_, gap)) {
      break;
    }
    // Every match explained as initialization's verification would have it.
    bool explained = true;
    for (const PointPair& pair : pairs_)
      explained = explained && (T * pair.p_source - pair.p_target).norm() <= options_.init.verify_gate;
    if (!explained) break;
    resolved[i] = T;
    T_next = T;
    t_next = held_[i].stamp;
    first = i;
  }
  const bool joined = first < num_held_;
  if (joined) {
    // Into the window ahead of this scan, each with its own detections.
    ClearWindow();
    for (int i = first; i < num_held_; ++i) {
      detections_.swap(held_[i].detections);
      points_.swap(held_[i].points);
      AddToWindow(held_[i].stamp, resolved[i], /*afresh=*/false);
      detections_.swap(held_[i].detections);
      points_.swap(held_[i].points);
    }
  }
  num_held_ = 0;
  return joined;
}

bool LocalizerImpl::FollowWindow(double stamp, const Pose2& T_map_lidar) {
  if (!follow_window_ || window_scans_ == 0) return false;
  AddToWindow(stamp, T_map_lidar, /*afresh=*/false);
  Pose2 T_map_vehicle;
  Eigen::Matrix3d cov;
  Eigen::Vector3d twist;
  double rms = 0.0;
  if (!WindowFix(stamp, T_map_lidar, &T_map_vehicle, &cov, &twist, &rms)) return false;
  FillWindowResult(T_map_vehicle, cov, rms);
  Accept(stamp, T_map_vehicle, cov, /*twist_measured=*/true);
  return true;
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
  if (!(fit.max_whitened <= options_.tracking.fuse_max_residual)) return false;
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
