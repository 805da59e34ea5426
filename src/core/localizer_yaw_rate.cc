// De-skew, the scan's own yaw rate, and the yaw-rate search: what keeps a
// LiDAR-only track through corner ramps and S-bends.
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>

#include "localizer_impl.h"

namespace reflo::internal {

// De-skew with a twist that changes linearly in time: twist at t_ref, accel per second. Each
// detection uses the twist at the middle of its own interval to the scan end.
void LocalizerImpl::DeskewVarying(double stamp, const Eigen::Vector3d& twist, double t_ref,
                                  const Eigen::Vector3d& accel) {
  points_.clear();
  for (const Detection& d : detections_) {
    const Eigen::Vector3d tw = twist + accel * (0.5 * (d.time + stamp) - t_ref);
    points_.push_back(DeskewToEnd(d.p_lidar, d.time, stamp, tw, T_vehicle_lidar_));
  }
}

void LocalizerImpl::DeskewWith(double stamp, const Eigen::Vector3d& twist) {
  if (options_.motion.deskew == DeskewMode::kPerBeam) {
    DeskewVarying(stamp, twist, stamp, Eigen::Vector3d::Zero());
    return;
  }
  points_.clear();
  for (const Detection& d : detections_) points_.push_back(d.p_lidar);
}

// Without odometry the de-skew twist comes from fixes before this scan and
// lags a yaw-rate ramp by about 0.1 s: 0.5 rad/s at a corner entry, which
// turns the scan's first beams by 1 deg; at a ramp's end it overshoots. So
// the yaw rate is also estimated from the scan's own matches
// (EstimateScanYawRate), weighed against the one used, and where they differ
// the scan is de-skewed with it and solved again.
// kBent when that yaw rate contradicts the fix and the scan cannot be solved
// with it: the fix must not be reported.
LocalizerImpl::Redeskew LocalizerImpl::RedeskewFromFix(double stamp, double dt, const Pose2& T_pred,
                                                       const Eigen::Vector3d& used, Pose2* T_map_vehicle) {
  if (options_.motion.deskew != DeskewMode::kPerBeam || !(dt > 0.0) || dt > kMaxRedeskewInterval ||
      motion_.OdometryCovers(stamp, stamp)) {
    return Redeskew::kKept;
  }
  const double t_mid = stamp - 0.5 * dt;
  Eigen::Vector3d previous;
  double t_previous = 0.0;
  const double between = NormalizeAngle(T_map_vehicle->theta - motion_.last_pose().theta) / dt;
  const double yaw_accel = motion_.HistoryTwistAt(&previous, &t_previous) && t_mid - t_previous > 0.02
                               ? (between - previous.z()) / (t_mid - t_previous)
                               : 0.0;
  // Driving straight and steadily, the scan's own yaw rate is not worth its
  // cost (twice the step's) unless the fix or the model shows the rate
  // changing. In a turn, or after a dropped scan, it is always estimated: the
  // heading of a scan de-skewed with the old rate agrees with that rate, so
  // neither shows a ramp-out that began within the scan (turn_ramps seed 1:
  // the rate used 0.11 rad/s off, heading 0.26 deg off).
  const bool after_drop = dt > 1.5 * kScanPeriod;
  if (!after_drop && std::abs(used.z()) < kTurningYawRate && std::abs(between - used.z()) < kRedeskewYawRate &&
      std::abs(yaw_accel) < kRedeskewYawAccel && std::abs(motion_.yaw_accel()) < kRedeskewYawAccel) {
    return Redeskew::kKept;
  }
  BuildTimedMatches();
  // The scan's own yaw rate and acceleration (the fitted one as its prior)...
  const double t_ref = stamp - 0.5 * std::min(dt, kScanPeriod);
  ScanTwistResult scan_twist;
  if (!EstimateScanYawRate(timed_.data(), static_cast<int>(timed_.size()), stamp, t_ref, motion_.yaw_accel(),
                           used, *T_map_vehicle * T_vehicle_lidar_, T_vehicle_lidar_, &scan_twist) ||
      !(scan_twist.sigma_yaw_rate <= kMaxScanYawRateSigma)) {
    return Redeskew::kKept;
  }
  // The fitted yaw acceleration lags a ramp's end by the fit's span: the scan
  // may already turn steadily, so a steady turn is tried too (turn_ramps seed
  // 3: -4.0 rad/s^2 kept after the ramp ended, the scan's rate 0.1 rad/s over,
  // heading 0.25 deg off).
  ScanTwistResult steady;
  if (std::abs(motion_.yaw_accel()) >= kRedeskewYawAccel &&
      EstimateScanYawRate(timed_.data(), static_cast<int>(timed_.size()), stamp, t_ref, 0.0, used,
                          *T_map_vehicle * T_vehicle_lidar_, T_vehicle_lidar_, &steady) &&
      steady.sigma_yaw_rate <= kMaxScanYawRateSigma) {
    // One scan hardly tells the two apart (chi2 within 1 of each other at a
    // ramp's end): they are weighed by their likelihoods.
    const double p_steady = 1.0 / (1.0 + std::exp(0.5 * (steady.chi2 - scan_twist.chi2)));
    scan_twist.yaw_rate += p_steady * (steady.yaw_rate - scan_twist.yaw_rate);
    scan_twist.yaw_accel += p_steady * (steady.yaw_accel - scan_twist.yaw_accel);
    if (p_steady > 0.5) scan_twist.T_map_lidar = steady.T_map_lidar;
  }
  // ... weighed against the one used, whose error grows with the yaw
  // acceleration (it lags by about 0.1 s). The scan's is biased by a few
  // 0.01 rad/s (centres of a turning scan), so its sigma has a floor: in a
  // steady turn the one used wins (uturn_survey: -0.82..-0.94 rad/s from the
  // scans where -0.80 was true and used).
  const double accel_seen = std::max(std::abs(motion_.yaw_accel()), std::abs(yaw_accel));
  // And it is as old as the last fix: after dropped scans a ramp may have
  // begun unseen (turn_ramps seed 2: two drops at a ramp's end, the rate used
  // 0.11 rad/s off, the scan's own weighed at 0.2, heading 0.25 deg off).
  const double unseen = options_.motion.sigma_yaw_accel * std::max(0.0, t_ref - motion_.last_stamp());
  const double var_used =
      kUsedYawRateSigma * kUsedYawRateSigma + std::pow(kYawRateLag * accel_seen, 2) + unseen * unseen;
  const double var_scan = std::pow(std::max(scan_twist.sigma_yaw_rate, kScanYawRateSigmaFloor), 2);
  // A scan that plainly contradicts the yaw rate used (a ramp starting or
  // ending between two fixes) is believed alone.
  const double innovation = scan_twist.yaw_rate - used.z();
  const double w_scan = innovation * innovation > kYawRateGate * kYawRateGate * (var_used + var_scan)
                            ? 1.0
                            : var_used / (var_used + var_scan);
  double yaw_rate = used.z() + w_scan * (scan_twist.yaw_rate - used.z());
  double accel = w_scan * scan_twist.yaw_accel + (1.0 - w_scan) * motion_.yaw_accel();
  // A ramp's onset: the model has no yaw acceleration yet, and one scan hardly
  // shows its own (prior-bound), but the rate the scan shows against the one
  // of the interval before does (turn_ramps seed 2: -4.7 rad/s^2 true, 0 used,
  // the scan de-skewed with a constant rate and its heading 0.22 deg off). A
  // step in the rate looks the same, so the ramp is weighed against a rate
  // held over the scan by their likelihoods.
  ScanTwistResult ramp;
  if (std::abs(motion_.yaw_accel()) < kRedeskewYawAccel &&
      std::abs(innovation) > kYawRateGate * std::sqrt(var_scan) &&
      EstimateScanYawRate(timed_.data(), static_cast<int>(timed_.size()), stamp, t_ref,
                          (scan_twist.yaw_rate - used.z()) / dt, used, scan_twist.T_map_lidar, T_vehicle_lidar_,
                          &ramp) &&
      ramp.sigma_yaw_rate <= kMaxScanYawRateSigma) {
    const double p_ramp = 1.0 / (1.0 + std::exp(0.5 * (ramp.chi2 - scan_twist.chi2)));
    yaw_rate += w_scan * p_ramp * (ramp.yaw_rate - scan_twist.yaw_rate);
    accel += w_scan * p_ramp * (ramp.yaw_accel - scan_twist.yaw_accel);
  }
  if (std::abs(yaw_rate - used.z()) < kRedeskewYawRate) return Redeskew::kKept;
  DeskewVarying(stamp, Eigen::Vector3d(used.x(), used.y(), yaw_rate), t_ref,
                Eigen::Vector3d(0.0, 0.0, accel));
  // Solved again from the scan-twist pose, which goes with this de-skew (the
  // first fix of a badly bent scan can be degrees off, beyond the gates).
  const Pose2 T_start = w_scan > 0.5 ? scan_twist.T_map_lidar : *T_map_vehicle * T_vehicle_lidar_;
  Pose2 T_again;
  if (Solve(T_start, options_.matching.prediction_sigma_xy, options_.matching.prediction_sigma_theta,
            &T_again) == Attempt::kOk &&
      !IsJump(T_again, T_pred, dt)) {
    *T_map_vehicle = T_again;
    return Redeskew::kSolvedAgain;
  }
  // The scan's own yaw rate contradicts the one the first fix was made with:
  // that fix is bent, not a pose to report (a 1.2 rad/s step gave one 1.9 deg off).
  if (std::abs(yaw_rate - used.z()) > kRedeskewContradiction) {
    ClearFix();
    return Redeskew::kBent;
  }
  // The first solve stands (its result fields are restored by solving it again).
  DeskewWith(stamp, used);
  Solve(*T_map_vehicle * T_vehicle_lidar_, options_.matching.prediction_sigma_xy,
        options_.matching.prediction_sigma_theta, T_map_vehicle);
  return Redeskew::kKept;
}

// Without a measured velocity the scan is de-skewed with the carried one,
// decayed to zero after a long blind stretch, while the vehicle may move at
// 2 m/s: 0.1 m in one revolution. Backing out of a corridor, the reflectors
// it sees lie on both sides of the scan's seam (beam 0 points backwards), so
// the two groups disagree by that much (recovery: rms 40 mm, refused as weak
// geometry for 1-2 s, and a tentative fix 77 mm off). The scan's own twist
// de-skews it and it is solved again; the better fit is kept, and its
// covariance includes the twist's uncertainty.
std::optional<Eigen::Vector3d> LocalizerImpl::SolveWithScanTwist(double stamp, const Pose2& T_init_lidar,
                                                                 const TwistPrior* prior, Attempt* attempt,
                                                                 Pose2* T_map_vehicle) {
  // Odometry de-skews well; a lost track's old poses measured a velocity seconds ago.
  if (options_.motion.deskew != DeskewMode::kPerBeam || motion_.OdometryCovers(stamp - kScanPeriod, stamp)) {
    return std::nullopt;
  }
  const double sxy = options_.matching.prediction_sigma_xy, sth = options_.matching.prediction_sigma_theta;
  const bool first_ok = *attempt == Attempt::kOk;
  const double rms_first = first_ok ? result_.rms : std::numeric_limits<double>::infinity();
  const Pose2 T_start = first_ok ? *T_map_vehicle * T_vehicle_lidar_ : T_init_lidar;
  const Eigen::Vector3d used = motion_.DeskewTwist(stamp);
  matcher_.AssociateWithSigma(points_, T_start, sxy, sth, &matches_);
  BuildTimedMatches();
  const MotionOptions& mo = options_.motion;
  const Eigen::Vector3d prior_sigma = prior ? prior->sigma : WeakTwistSigma();
  ScanTwistFit fit;
  bool use = static_cast<int>(timed_.size()) >= kMinScanTwistMatches &&
             EstimateScanTwist(timed_.data(), static_cast<int>(timed_.size()), stamp, prior ? prior->twist : used,
                               prior_sigma, T_start, T_vehicle_lidar_, &fit) &&
             std::sqrt(fit.twist_cov(0, 0) + fit.twist_cov(1, 1)) <= kMaxScanTwistSpeedSigma &&
             fit.twist.head<2>().norm() <= mo.max_speed && std::abs(fit.twist.z()) <= mo.max_yaw_rate;
  // Only a twist the scan plainly shows: free, it also fits the noise of a
  // standing vehicle's scan (init with 4 reflectors: 0.79 -> 2.65 mm mean).
  if (use) {
    const Eigen::Vector3d d = fit.twist - used;
    use = d.dot(fit.twist_cov.ldlt().solve(d)) > kScanTwistGate * kScanTwistGate;
  }
  Pose2 T_second;
  if (use) {
    DeskewWith(stamp, fit.twist);
    ClearFix();
    use = Solve(fit.T_map_lidar, sxy, sth, &T_second) == Attempt::kOk && result_.rms < rms_first;
  }
  if (use) {
    // The pose with the twist free, as uncertain as the residuals say.
    const double scale = ResidualScale(result_.rms);
    const Eigen::Matrix3d cov_twist = TransformCovariance(fit.pose_cov * (scale * scale),
                                                          T_second * T_vehicle_lidar_, T_lidar_vehicle_);
    if (cov_twist.trace() > fix_cov_.trace()) fix_cov_ = cov_twist;
    if (cov_twist.trace() > result_.covariance.trace()) result_.covariance = cov_twist;
    const double sigma = std::sqrt(std::max(0.0, fix_cov_(0, 0) + fix_cov_(1, 1)));
    use = sigma <= options_.status.max_position_sigma;
  }
  if (use) {
    *attempt = Attempt::kOk;
    *T_map_vehicle = T_second;
    return fit.twist;
  }
  // The first solve stands (its result fields are restored by solving it again).
  DeskewWith(stamp, used);
  ClearFix();
  *attempt = Solve(T_init_lidar, sxy, sth, T_map_vehicle);
  return std::nullopt;
}

void LocalizerImpl::AddInitCandidate(double stamp, const Pose2& T_map_vehicle) {
  if (num_candidates_ > 0) {
    const int last = (candidate_head_ + kMaxCandidates - 1) % kMaxCandidates;
    const double dt = stamp - candidate_stamps_[last];
    // A hypothesis the vehicle could not have driven to, or one too far apart in time, starts afresh.
    if (!(dt > 0.0) || dt > kMaxCandidateGap || IsJump(T_map_vehicle, candidates_[last], dt)) num_candidates_ = 0;
  }
  candidates_[candidate_head_] = T_map_vehicle;
  candidate_stamps_[candidate_head_] = stamp;
  candidate_head_ = (candidate_head_ + 1) % kMaxCandidates;
  num_candidates_ = std::min(num_candidates_ + 1, kMaxCandidates);
}

bool LocalizerImpl::CandidateTwist(double stamp, TwistPrior* prior) const {
  if (num_candidates_ < kMinCandidates) return false;
  const int newest = (candidate_head_ + kMaxCandidates - 1) % kMaxCandidates;
  const int oldest = (candidate_head_ + kMaxCandidates - num_candidates_) % kMaxCandidates;
  // Hypotheses from before a blind stretch say nothing of this scan's motion.
  if (!(stamp - candidate_stamps_[newest] <= kMaxCandidateGap)) return false;
  const double span = candidate_stamps_[newest] - candidate_stamps_[oldest];
  if (!(span >= kMinCandidateSpan)) return false;
  const Pose2 T_old_new = candidates_[oldest].inverse() * candidates_[newest];
  // The mean twist over the span, in the frame of the middle of it.
  const Eigen::Vector3d twist = LogSE2(T_old_new) / span;
  // Its noise from how far the hypotheses between stray from that motion.
  double sum_xy = 0.0, sum_th = 0.0;
  int n = 0;
  for (int k = 1; k + 1 < num_candidates_; ++k) {
    const int i = (oldest + k) % kMaxCandidates;
    const Pose2 expected = candidates_[oldest] * ExpSE2(twist, candidate_stamps_[i] - candidate_stamps_[oldest]);
    sum_xy += (candidates_[i].translation() - expected.translation()).squaredNorm() / 2.0;
    const double dth = NormalizeAngle(candidates_[i].theta - expected.theta);
    sum_th += dth * dth;
    ++n;
  }
  const double s_xy = n > 0 ? std::sqrt(sum_xy / n) : 0.0, s_th = n > 0 ? std::sqrt(sum_th / n) : 0.0;
  // Two ends, each that noisy, over the span; with floors for a lucky spread.
  const double sv = std::max(kCandidateSpeedSigmaFloor, std::sqrt(2.0) * s_xy / span);
  const double sw = std::max(kCandidateYawRateSigmaFloor, std::sqrt(2.0) * s_th / span);
  prior->twist = twist;
  prior->sigma = Eigen::Vector3d(sv, sv, sw);
  return twist.allFinite();
}

// timed_: matches_ as measured (each detection at its own beam time) with its centre's noise.
void LocalizerImpl::BuildTimedMatches(double range_radii) {
  timed_.clear();
  for (const Match& m : matches_) {
    const Detection& d = detections_[m.detection];
    double sigma_range = 0.0, sigma_bearing = 0.0;
    CentreSigmas(d, &sigma_range, &sigma_bearing, range_radii);
    timed_.push_back(TimedMatch{d.p_lidar, d.time, nav_index_.point(m.map_index), sigma_range, sigma_bearing});
  }
}

// s between the first and the last matched detection of the scan.
double LocalizerImpl::MatchedTimeSpread() const {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Match& m : matches_) {
    lo = std::min(lo, detections_[m.detection].time);
    hi = std::max(hi, detections_[m.detection].time);
  }
  return hi > lo ? hi - lo : 0.0;
}

// The points and matches of the attempt at the prediction, for the fusion and relocalization after it.
void LocalizerImpl::RestoreAttempt(double stamp, const Pose2& T_pred, double sxy, double sth) {
  Deskew(stamp);
  Pose2 unused;
  Solve(T_pred * T_vehicle_lidar_, sxy, sth, &unused);
  ClearFix();
}

// Without odometry a yaw rate that reverses (an S-bend) or a dropped scan in
// a corner leaves the predicted yaw rate 1 rad/s off: the prediction is then
// degrees off and the scan itself bent by the wrong de-skew, so neither the
// gates nor a relocalization can match it. Trying a few yaw rates around the
// predicted one, each with its own prediction and de-skew, finds the one the
// scan agrees with. The best fix (most matches, then lowest rms) is kept.
bool LocalizerImpl::SearchYawRate(double stamp, double dt, const Pose2& T_pred, double sxy, double sth,
                                  Pose2* T_map_vehicle) {
  if (options_.motion.deskew != DeskewMode::kPerBeam || !(dt > 0.0) || dt > kMaxRedeskewInterval ||
      motion_.OdometryCovers(motion_.last_stamp(), stamp) ||
      static_cast<int>(detections_.size()) < options_.matching.min_matched) {
    return false;
  }
  const Eigen::Vector3d base = motion_.DeskewTwist(stamp);
  int best = -1;
  double best_score = -1.0;
  Pose2 T;
  for (int k = 0; k < kNumYawRateSteps; ++k) {
    const Eigen::Vector3d twist = base + Eigen::Vector3d(0.0, 0.0, kYawRateSteps[k]);
    if (std::abs(twist.z()) > options_.motion.max_yaw_rate) continue;
    const Pose2 T_try = motion_.last_pose() * ExpSE2(twist, dt);
    DeskewWith(stamp, twist);
    if (Solve(T_try * T_vehicle_lidar_, sxy, sth, &T) != Attempt::kOk || IsJump(T, T_pred, dt)) continue;
    // Only a fix that pins the heading far better than the steps' spacing can
    // tell yaw rates apart: with weak geometry any of them fits (recovery
    // scenario: 5 false-confidence scans in the corridor without this).
    if (!(std::sqrt(std::max(0.0, fix_cov_(2, 2))) <= kYawRateStepSpacing * dt / 3.0)) continue;
    // And the matched reflectors must be seen over a good part of the scan: a
    // yaw rate bends a scan only between reflectors seen at different times;
    // seen at one moment it just turns them all, like a heading error.
    if (MatchedTimeSpread() < kMinYawRateTimeSpread) continue;
    // A wrong rate leaves the de-skewed scan bent: only a tight fit counts (a
    // heading jump, which the relocalization handles, otherwise passes as a
    // rate with rms 30 mm and more: BM_WholeStepRelocalizing300).
    if (!(result_.rms <= kMaxYawRateSearchRms)) continue;
    const double score = result_.matched - std::min(1.0, result_.rms / options_.status.good_rms);
    if (score > best_score) {
      best_score = score;
      best = k;
    }
  }
  if (best < 0) {
    RestoreAttempt(stamp, T_pred, sxy, sth);
    return false;
  }
  const Eigen::Vector3d twist = base + Eigen::Vector3d(0.0, 0.0, kYawRateSteps[best]);
  DeskewWith(stamp, twist);
  ClearFix();
  if (Solve((motion_.last_pose() * ExpSE2(twist, dt)) * T_vehicle_lidar_, sxy, sth, T_map_vehicle) !=
      Attempt::kOk) {
    RestoreAttempt(stamp, T_pred, sxy, sth);
    return false;
  }
  if (RedeskewFromFix(stamp, dt, T_pred, twist, T_map_vehicle) == Redeskew::kBent) {
    RestoreAttempt(stamp, T_pred, sxy, sth);
    return false;
  }
  return true;
}

}  // namespace reflo::internal
