// A scan while tracking: gated association at the prediction, then weak-scan
// fusion, the yaw-rate search and relocalization before a scan is a miss.
#include <algorithm>
#include <cmath>

#include "localizer_impl.h"

namespace reflo::internal {

bool LocalizerImpl::IsJump(const Pose2& T_map_vehicle, const Pose2& T_pred, double dt) const {
  const double dtrans = (T_map_vehicle.translation() - T_pred.translation()).norm();
  const double drot = std::abs(NormalizeAngle(T_map_vehicle.theta - T_pred.theta));
  return dtrans > options_.motion.max_speed * dt + options_.motion.jump_slack_translation ||
         drot > options_.motion.max_yaw_rate * dt + options_.motion.jump_slack_rotation;
}

// One scan while tracking: gated association at the prediction (re-de-skewed
// with the scan's own yaw rate where it changed); when that fails, yaw rates
// around the predicted one are tried, a weak scan is fused with the prediction,
// or the scan relocalizes near it; only when all of that fails is the scan a
// miss (status 4, or 5 after status.max_consecutive_failures of them).
void LocalizerImpl::Track(double stamp) {
  const double dt = std::max(0.0, stamp - motion_.last_stamp());
  const Pose2 T_pred = motion_.Predict(stamp);
  const Eigen::Matrix3d P_pred = PredictedCovariance(stamp);
  const Eigen::Matrix3d P_pred_lidar = TransformCovariance(P_pred, T_pred, T_vehicle_lidar_);
  Deskew(stamp);
  // The gates: the model's uncertainty, and at least the per-scan sigmas
  // inflated with every missed scan and long gap (as before the model knew it).
  const double inflation = (1.0 + failures_) * std::max(1.0, dt / 0.1);
  const double sxy = std::max(options_.matching.prediction_sigma_xy * inflation,
                              std::sqrt(std::max(P_pred_lidar(0, 0), P_pred_lidar(1, 1))));
  const double sth =
      std::max(options_.matching.prediction_sigma_theta * inflation, std::sqrt(P_pred_lidar(2, 2)));
  const double radius = std::min(options_.tracking.reloc_max_radius,
                                 options_.tracking.reloc_radius + options_.tracking.reloc_radius_growth * dt);
  FailReason reason = FailReason::kNone;
  if (TrackAt(stamp, dt, T_pred, P_pred_lidar, sxy, sth, radius, options_.tracking.fuse_max_prior_sigma,
              /*alias_radius=*/0.0, &reason)) {
    // Reported without the window: the window is done.
    const bool by_window = window_scans_ > 0 && window_stamps_[window_scans_ - 1] == stamp;
    if (IsLocalized(result_.status) && !by_window) StopFollowingWindow();
    return;
  }
  StopFollowingWindow();
  Miss(stamp, T_pred, DetectionReason(reason));
}

Eigen::Matrix3d LocalizerImpl::PredictedCovariance(double stamp) const {
  const PredictionNoise q = motion_.Noise(stamp);
  return P_ + Eigen::Vector3d(q.sigma_xy * q.sigma_xy, q.sigma_xy * q.sigma_xy, q.sigma_theta * q.sigma_theta)
                  .asDiagonal()
                  .toDenseMatrix();
}

bool LocalizerImpl::TrackAt(double stamp, double dt, const Pose2& T_pred, const Eigen::Matrix3d& P_pred_lidar,
                            double sxy, double sth, double reloc_radius, double max_prior_sigma,
                            double alias_radius, FailReason* reason) {
  const Pose2 T_pred_lidar = T_pred * T_vehicle_lidar_;
  Pose2 T_map_vehicle;
  Attempt attempt = Solve(T_pred_lidar, sxy, sth, &T_map_vehicle);
  *reason = ReasonOf(attempt);
  // A prediction that uncertain could have matched a shifted copy of the
  // constellation just as well: only relocalization, which tests for that, may fix it.
  if (AliasWithin(alias_radius)) {
    *reason = FailReason::kRelocAmbiguous;
    attempt = Attempt::kFewMatches;
    matches_.clear();
  } else if (attempt == Attempt::kOk) {
    if (IsJump(T_map_vehicle, T_pred, dt)) {
      *reason = FailReason::kJump;
    } else if (RedeskewFromFix(stamp, dt, T_pred, motion_.DeskewTwist(stamp), &T_map_vehicle) !=
               Redeskew::kBent) {
      Accept(stamp, T_map_vehicle, fix_cov_);
      return true;
    } else {
      *reason = FailReason::kRms;
      RestoreAttempt(stamp, T_pred, sxy, sth);
    }
  }
  const Pose2 T_poor_fit = T_map_vehicle;
  if (SearchYawRate(stamp, dt, T_pred, sxy, sth, &T_map_vehicle)) {
    Accept(stamp, T_map_vehicle, fix_cov_);
    return true;
  }
  // A poor fit that no constant yaw rate unbends (a rate changing within the
  // scan): the scan's own yaw rate and acceleration may (turn_ramps seed 4,
  // an S-bend: 6 matches at rms 58 mm, else fused with the prediction and
  // reported 0.45 deg off). Reported only when solved again with them, and
  // only in a turn: driving straight, a poor fit is far reflectors hit by a
  // beam or two, whose yaw rate is noise (recovery: 0.14 deg off at status 1).
  const Eigen::Vector3d used = motion_.DeskewTwist(stamp);
  const bool turning =
      options_.motion.deskew == DeskewMode::kPerBeam &&
      (std::abs(used.z()) >= kTurningYawRate || std::abs(motion_.yaw_accel()) >= kRedeskewYawAccel);
  if (attempt == Attempt::kPoorFit && turning && !IsJump(T_poor_fit, T_pred, dt)) {
    // The model's own yaw acceleration first: the de-skew twist leaves it out
    // (DeskewTwist) and lags a ramp by 0.1 s, 0.47 rad/s in an S-bend.
    Eigen::Vector3d twist;
    double t_ref = 0.0;
    if (motion_.HistoryTwistAt(&twist, &t_ref)) {
      DeskewVarying(stamp, twist, t_ref, Eigen::Vector3d(motion_.accel(), 0.0, motion_.yaw_accel()));
      ClearFix();
      if (Solve(T_poor_fit * T_vehicle_lidar_, options_.matching.prediction_sigma_xy,
                options_.matching.prediction_sigma_theta, &T_map_vehicle) == Attempt::kOk &&
          !IsJump(T_map_vehicle, T_pred, dt)) {
        Accept(stamp, T_map_vehicle, fix_cov_);
        return true;
      }
      RestoreAttempt(stamp, T_pred, sxy, sth);
    }
    T_map_vehicle = T_poor_fit;
    if (RedeskewFromFix(stamp, dt, T_pred, used, &T_map_vehicle) == Redeskew::kSolvedAgain) {
      Accept(stamp, T_map_vehicle, fix_cov_);
      return true;
    }
    RestoreAttempt(stamp, T_pred, sxy, sth);
  }
  // A weak scan whose matches agree with a good prediction updates it.
  const bool weak = attempt == Attempt::kWeakGeometry || attempt == Attempt::kPoorFit ||
                    (attempt == Attempt::kFewMatches &&
                     static_cast<int>(matches_.size()) >= options_.tracking.fuse_min_matched);
  if (weak && options_.tracking.fuse_weak && PriorIsGood(stamp, P_pred_lidar, max_prior_sigma) &&
      Fuse(stamp, T_pred_lidar, P_pred_lidar)) {
    return true;
  }
  // Plenty of detections that do not match where the prediction says: look around it.
  if (options_.tracking.relocalize && static_cast<int>(points_.size()) >= options_.init.min_reflectors) {
    const SearchRegion region{T_pred_lidar.translation(), reloc_radius};
    const InitResult reloc = NavInitializer().Run(points_, &region);
    if (reloc.outcome == InitOutcome::kLocked) {
      ClearFix();
      const Attempt again = Solve(reloc.T_map_lidar, options_.matching.prediction_sigma_xy,
                                  options_.matching.prediction_sigma_theta, &T_map_vehicle);
      if (again == Attempt::kOk && !IsJump(T_map_vehicle, T_pred, dt)) {
        Accept(stamp, T_map_vehicle, fix_cov_);
        return true;
      }
      *reason = again == Attempt::kOk ? FailReason::kJump : ReasonOf(again);
    } else if (reloc.outcome == InitOutcome::kAmbiguous) {
      *reason = FailReason::kRelocAmbiguous;
    }
  }
  return false;
}

// Lost, but with odometry over the whole time since the last fix: the
// dead-reckoned pose, with the covariance the odometry's noise gives it, is a
// prediction like any other while it is certain enough (recovery with
// odometry: 14-60 mm off after 9.6 s blind, yet global initialization was
// refused for 1.6 s on 4-5 reflectors in a corridor as weak or ambiguous).
bool LocalizerImpl::TrackDeadReckoned(double stamp) {
  const TrackingOptions& o = options_.tracking;
  if (!(o.dead_reckoning_max_sigma > 0.0) || !motion_.has_pose()) return false;
  const double t0 = motion_.last_stamp();
  if (!(stamp > t0) || !motion_.OdometryCovers(t0, stamp)) return false;
  const Pose2 T_pred = motion_.Predict(stamp);
  // The last fix's heading error displaces the dead-reckoned pose along the whole way.
  const PredictionNoise q = motion_.OdometryDrift(stamp);
  const double from_heading =
      (T_pred.translation() - motion_.last_pose().translation()).norm() * std::sqrt(std::max(0.0, P_(2, 2)));
  const double sxy_drift = q.sigma_xy + from_heading;
  const Eigen::Matrix3d P_pred =
      P_ + Eigen::Vector3d(sxy_drift * sxy_drift, sxy_drift * sxy_drift, q.sigma_theta * q.sigma_theta)
               .asDiagonal()
               .toDenseMatrix();
  const Eigen::Matrix3d P_pred_lidar = TransformCovariance(P_pred, T_pred, T_vehicle_lidar_);
  // The odometry's uncertainty is the honest one: no inflation by the misses.
  const double sigma_axis = std::sqrt(std::max(P_pred_lidar(0, 0), P_pred_lidar(1, 1)));
  const double sxy = std::max(options_.matching.prediction_sigma_xy, sigma_axis);
  const double sth = std::max(options_.matching.prediction_sigma_theta, std::sqrt(P_pred_lidar(2, 2)));
  if (!(std::sqrt(std::max(0.0, P_pred_lidar(0, 0) + P_pred_lidar(1, 1))) <= o.dead_reckoning_max_sigma)) {
    return false;
  }
  // The region must hold the truth (3 sigma) for its ambiguity test to mean anything.
  const double radius = std::clamp(3.0 * sxy, o.reloc_radius, o.reloc_max_radius);
  FailReason reason = FailReason::kNone;
  // The association prefers an alias over the truth once the prediction is
  // half the alias's shift off; 3 sigma of it is 6 sigma of shift.
  if (!TrackAt(stamp, stamp - t0, T_pred, P_pred_lidar, sxy, sth, radius, o.dead_reckoning_max_sigma,
               6.0 * sigma_axis, &reason)) {
    Deskew(stamp);  // the attempts may have left the points de-skewed with another twist
    return false;
  }
  // A fused weak scan not certain enough to report (status 4) moves the
  // dead-reckoned pose and shrinks its covariance, but the track stays lost
  // until a scan is reported.
  if (IsLocalized(result_.status)) {
    state_ = TrackState::kTracking;
    lost_tentative_ = false;
  } else {
    result_.status = NavStatus::kFailure;
  }
  return true;
}

void LocalizerImpl::Miss(double stamp, const Pose2& T_pred, FailReason reason) {
  ClearFix();
  ++failures_;
  result_.T_map_vehicle = T_pred;
  result_.velocity = motion_.Twist(stamp);
  result_.reason = reason;
  if (failures_ >= options_.status.max_consecutive_failures) {
    // Lost: re-initialize, but keep the motion (it decays) for the de-skew and the coasting pose.
    state_ = TrackState::kLost;  // P_ stays the last fix's: dead reckoning grows from it
    result_.status = NavStatus::kFailure;
  } else {
    result_.status = NavStatus::kMismatch;
  }
}

bool LocalizerImpl::AliasWithin(double radius) {
  const int m = static_cast<int>(matches_.size());
  if (m == 0 || !(radius > 0.0)) return false;
  const int need = std::max(2, m - options_.matching.max_outliers);
  const double tol = options_.matching.max_gate;
  for (const Match& a : matches_) {
    const Eigen::Vector2d& r_a = nav_index_.point(a.map_index);
    near_.clear();
    nav_index_.QueryRadius(r_a, radius, &near_);
    for (int j : near_) {
      const Eigen::Vector2d shift = nav_index_.point(j) - r_a;
      if (shift.norm() <= tol) continue;  // inside the gate: the same place, not an alias
      int hits = 0;
      for (const Match& b : matches_) {
        const int k = nav_index_.Nearest(nav_index_.point(b.map_index) + shift, tol);
        hits += k >= 0 && k != b.map_index;
      }
      if (hits >= need) return true;
    }
  }
  return false;
}

bool LocalizerImpl::PriorIsGood(double stamp, const Eigen::Matrix3d& P_lidar, double max_sigma) const {
  // A twist the scans measured of themselves (SeedTwist) is a velocity too.
  if (!motion_.HasVelocity(stamp) && !motion_.HasSeededTwist()) return false;
  const double sigma = std::sqrt(std::max(0.0, P_lidar(0, 0) + P_lidar(1, 1)));
  return sigma <= max_sigma;
}

// Fuses matches_ with the prediction. True when the result is consistent
// with both (then the result is filled: status 3 within the sigma gate,
// else 4 with reason weak_geometry, and the track follows the fused pose).
bool LocalizerImpl::Fuse(double stamp, const Pose2& T_pred_lidar, const Eigen::Matrix3d& P_pred_lidar) {
  BuildObservations();
  // A reflector hit by one or two beams may be partly hidden (a wall edge, a
  // door frame): its centre can then be off by up to a radius across the beam,
  // and that bias repeats scan after scan, so the fusion, which would average
  // it as noise, gets it as bearing noise up front.
  for (size_t k = 0; k < observations_.size(); ++k) {
    if (detections_[matches_[k].detection].num_beams <= 2) {
      obs_sigma_bearing_[k] =
          std::hypot(obs_sigma_bearing_[k], 0.5 * reflector_radius_ / std::max(0.1, observations_[k].range));
    }
  }
  FusionResult f;
  if (FusePoseWithPrior(observations_.data(), obs_sigma_range_.data(), obs_sigma_bearing_.data(),
                        static_cast<int>(observations_.size()), T_pred_lidar, P_pred_lidar,
                        options_.refinement, &f) != SolveStatus::kOk) {
    return false;
  }
  if (!(f.innovation <= options_.tracking.fuse_max_innovation) ||
      !(f.max_residual <= options_.tracking.fuse_max_residual) || !(f.rms <= options_.status.normal_rms)) {
    return false;
  }
  // Residuals larger than their noise model scale the covariance up (2 per observation).
  f.covariance *= std::max(1.0, f.chi2 / (2.0 * static_cast<double>(observations_.size())));
  const Pose2 T_map_vehicle = f.T_map_lidar * T_lidar_vehicle_;
  const Eigen::Matrix3d cov_vehicle = TransformCovariance(f.covariance, f.T_map_lidar, T_lidar_vehicle_);
  FillAssociations(f.T_map_lidar);
  result_.matched = static_cast<int>(matches_.size());
  result_.rms = f.rms;
  result_.geometry = Geometry::kCollinear;
  result_.has_covariance = true;
  result_.covariance = cov_vehicle;
  // Right after a window's fix and without odometry, the prediction carries
  // the window's twist but not its uncertainty (the lateral speed is known
  // to 0.1-0.5 m/s), so the fusion trusts it too much (recovery seed 8: fused
  // scans 85 mm off at a 22 mm sigma); the window, which solves the twist
  // again with the new scan, goes first. With odometry the prediction is good.
  const bool window_first = !motion_.OdometryCovers(motion_.last_stamp(), stamp);
  if (window_first && FollowWindow(stamp, f.T_map_lidar)) return true;
  const double sigma = std::sqrt(std::max(0.0, f.covariance(0, 0) + f.covariance(1, 1)));
  if (sigma <= options_.tracking.fuse_max_position_sigma &&
      std::sqrt(std::max(0.0, f.covariance(2, 2))) <= options_.tracking.fuse_max_heading_sigma) {
    Accept(stamp, T_map_vehicle, cov_vehicle);  // kCollinear caps it at status 3
    return true;
  }
  if (!window_first && FollowWindow(stamp, f.T_map_lidar)) return true;
  // Consistent but not certain enough to report: the track follows it, the scan is status 4.
  motion_.AddPose(stamp, T_map_vehicle);
  P_ = cov_vehicle;
  result_.T_map_vehicle = T_map_vehicle;
  result_.velocity = motion_.Twist(stamp);
  result_.status = NavStatus::kMismatch;
  result_.reason = FailReason::kWeakGeometry;
  return true;
}

}  // namespace reflo::internal
