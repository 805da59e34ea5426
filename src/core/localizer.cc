// The localizer's per-scan state machine:
//   not localized (0) --init locks--> tracking (1/2/3, 4 on a missed scan)
//   tracking --max_consecutive_failures misses--> lost (5) --relocalization or init locks--> tracking
// While tracking, a scan is a miss only after gated association, weak-scan
// fusion with the prediction and relocalization near it have all failed; every
// status 0/4/5 result carries its FailReason.
#include "reflo/core/localizer.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "localizer_impl.h"

namespace reflo {
namespace internal {
namespace {

Status CheckMap(const ReflectorMap& map, const char* what) {
  if (map.reflectors.size() < 3) {
    return Status::InvalidInput(std::string(what) + " has " + std::to_string(map.reflectors.size()) +
                                " reflectors; at least 3 are needed");
  }
  for (const Reflector& r : map.reflectors) {
    if (!r.position.allFinite()) {
      return Status::InvalidInput(std::string(what) + ": reflector " + std::to_string(r.id) +
                                  " has a non-finite position");
    }
  }
  return Status::Ok();
}

}  // namespace

const LocalizationResult& LocalizerImpl::Process(const Scan& scan) {
  const double end = scan.EndTime();
  // A scan without a usable clock keeps the previous stamp: never a NaN in the output.
  const double stamp = std::isfinite(end) ? end : result_.stamp;
  extractor_.Extract(scan, &detections_);
  beam_step_ = std::isfinite(scan.angle_increment) ? std::abs(scan.angle_increment) : 0.0;
  result_.stamp = stamp;
  result_.detected = static_cast<int>(detections_.size());
  result_.reason = FailReason::kNone;
  ClearFix();
  if (state_ == TrackState::kTracking) {
    Track(stamp);
  } else {
    Initialize(stamp);
  }
  if (!result_.T_map_vehicle.allFinite()) {  // defensive: a solver must never leak a NaN
    result_.T_map_vehicle = motion_.has_pose() ? motion_.last_pose() : Pose2();
    result_.status = state_ == TrackState::kUninitialized ? NavStatus::kNotLocalized : NavStatus::kMismatch;
    if (result_.reason == FailReason::kNone) result_.reason = FailReason::kRms;
  }
  if (IsLocalized(result_.status)) {
    result_.reason = FailReason::kNone;
  } else if (scan.ranges.empty() || !std::isfinite(end)) {
    result_.reason = FailReason::kInvalidScan;
  } else if (result_.reason == FailReason::kNone) {
    result_.reason = DetectionReason(FailReason::kNoAssociation);
  }
  return result_;
}

void LocalizerImpl::SetPose(const Pose2& T_map_vehicle, double stamp) {
  if (!T_map_vehicle.allFinite() || !std::isfinite(stamp)) return;
  lost_tentative_ = false;
  ClearInitCandidates();
  motion_.Reset();
  motion_.AddPose(stamp, T_map_vehicle);
  P_ = Eigen::Vector3d(kSetPoseSigmaXy * kSetPoseSigmaXy, kSetPoseSigmaXy * kSetPoseSigmaXy,
                       kSetPoseSigmaTheta * kSetPoseSigmaTheta)
           .asDiagonal();
  state_ = TrackState::kTracking;
  failures_ = 0;
}

void LocalizerImpl::RequestReinitialization() {
  lost_tentative_ = false;
  ClearInitCandidates();
  motion_.Reset();
  state_ = TrackState::kUninitialized;
  failures_ = 0;
}

void LocalizerImpl::ClearFix() {
  result_.matched = 0;
  result_.rms = 0.0;
  result_.has_covariance = false;
  result_.covariance.setZero();
  result_.geometry = Geometry::kCoincident;
  associations_.clear();
}

// The reason when too few detections explain a failure better than `otherwise`.
FailReason LocalizerImpl::DetectionReason(FailReason otherwise) const {
  if (detections_.empty()) return FailReason::kNoDetections;
  if (static_cast<int>(detections_.size()) <
      std::min(options_.matching.min_matched, options_.init.min_reflectors)) {
    return FailReason::kFewDetections;
  }
  return otherwise;
}

void LocalizerImpl::Initialize(double stamp) {
  Deskew(stamp);  // the odometry's or the decaying last motion; zero before the first fix
  // First initialization: the initialization map (SORLA's workflow), then the
  // whole navigation map. Lost: the whole navigation map. A lost track's pose
  // is too stale to narrow the search: in a regular layout a region around it
  // can hold a shifted constellation and not the true one (measured in the
  // recovery scenario: a 3 m alias). With odometry since the last fix, the
  // dead-reckoned pose is tried first (TrackDeadReckoned).
  const bool lost = state_ == TrackState::kLost;
  if (lost && TrackDeadReckoned(stamp)) return;
  InitResult init;
  bool from_init_map = false;
  if (!lost || !global_initializer_) {
    init = initializer_.Run(points_);
    from_init_map = has_init_map_ && !lost;
  }
  if (init.outcome != InitOutcome::kLocked && global_initializer_) {
    init = global_initializer_->Run(points_);
    from_init_map = false;
  }
  FailReason reason = init.outcome == InitOutcome::kAmbiguous      ? FailReason::kInitAmbiguous
                      : init.outcome == InitOutcome::kNoHypothesis ? FailReason::kInitNoHypothesis
                                                                   : FailReason::kFewDetections;
  if (init.outcome == InitOutcome::kAmbiguous) HoldAmbiguous(stamp);
  if (init.outcome == InitOutcome::kLocked) {
    Pose2 T_map_vehicle;
    Attempt attempt = Solve(init.T_map_lidar, options_.matching.prediction_sigma_xy,
                            options_.matching.prediction_sigma_theta, &T_map_vehicle);
    TwistPrior prior;
    const bool has_prior = CandidateTwist(stamp, &prior);
    const std::optional<Eigen::Vector3d> scan_twist =
        SolveWithScanTwist(stamp, init.T_map_lidar, has_prior ? &prior : nullptr, &attempt, &T_map_vehicle);
    bool ok = attempt == Attempt::kOk;
    Eigen::Matrix3d cov = fix_cov_;
    if (!ok && from_init_map && init.rms <= options_.status.normal_rms) {
      // A separate initialization map whose reflectors the navigation map
      // does not hold: the initialization fit is the fix.
      ClearFix();
      T_map_vehicle = init.T_map_lidar * T_lidar_vehicle_;
      result_.matched = init.inliers;
      result_.rms = init.rms;
      result_.geometry = Geometry::kGood;
      const double s = std::max(init.rms, options_.refinement.sigma_range);
      cov = Eigen::Vector3d(s * s, s * s, 1e-4).asDiagonal();
      ok = true;
    }
    if (ok) {
      StartTracking(stamp, T_map_vehicle, cov, scan_twist, /*from_window=*/false);
      return;
    }
    reason = ReasonOf(attempt);
    AddInitCandidate(stamp, init.T_map_lidar * T_lidar_vehicle_);
    // One candidate: the chain has just started afresh.
    const bool joined = num_candidates_ == 1 && num_held_ > 0 && JoinHeldScans(stamp, init.T_map_lidar);
    AddToWindow(stamp, init.T_map_lidar, /*afresh=*/num_candidates_ == 1 && !joined);
    Eigen::Vector3d twist;
    double rms = 0.0;
    if (WindowFix(stamp, init.T_map_lidar, &T_map_vehicle, &cov, &twist, &rms)) {
      FillWindowResult(T_map_vehicle, cov, rms);
      StartTracking(stamp, T_map_vehicle, cov, twist, /*from_window=*/true);
      return;
    }
  }
  ClearFix();
  result_.reason = DetectionReason(reason);
  if (lost) {
    result_.status = NavStatus::kFailure;
    result_.T_map_vehicle = motion_.has_pose() ? motion_.Predict(stamp) : Pose2();  // coasting
    result_.velocity = motion_.Twist(stamp);
  } else {
    result_.status = NavStatus::kNotLocalized;
    result_.T_map_vehicle = Pose2();
    result_.velocity.setZero();
  }
}

void LocalizerImpl::StartTracking(double stamp, const Pose2& T_map_vehicle, const Eigen::Matrix3d& cov_vehicle,
                                  const std::optional<Eigen::Vector3d>& twist, bool from_window) {
  const bool lost = state_ == TrackState::kLost;
  if (from_window) {
    num_held_ = 0;
    follow_window_ = true;  // the weak scans after it join the window (FollowWindow)
  } else {
    ClearInitCandidates();
  }
  motion_.Reset(/*carry_velocity=*/true);
  if (twist) motion_.SeedTwist(stamp, *twist);
  failures_ = 0;
  lost_tentative_ = lost;
  state_ = TrackState::kTracking;
  Accept(stamp, T_map_vehicle, cov_vehicle, /*twist_measured=*/from_window);
}

void LocalizerImpl::FillWindowResult(const Pose2& T_map_vehicle, const Eigen::Matrix3d& cov_vehicle, double rms) {
  const int matched = static_cast<int>(matches_.size());  // this scan's, as AddToWindow associated them
  ClearFix();
  FillAssociations(T_map_vehicle * T_vehicle_lidar_);
  result_.matched = matched;
  result_.rms = rms;
  result_.geometry = Geometry::kCollinear;  // a window of weak scans: status 3 at best
  result_.has_covariance = true;
  result_.covariance = cov_vehicle;
}

void LocalizerImpl::Accept(double stamp, const Pose2& T_map_vehicle, const Eigen::Matrix3d& cov_vehicle,
                           bool twist_measured) {
  // Before the velocity is known the scan cannot be de-skewed, and a weak
  // geometry hides the resulting error from the rms (corridor_exit, seed 3:
  // a first fix after 15 s blind 119 mm off at rms 7.6 mm).
  const double sigma = std::sqrt(std::max(0.0, cov_vehicle(0, 0) + cov_vehicle(1, 1)));
  const bool tentative = !twist_measured && !motion_.HasVelocity(stamp) &&
                         (result_.rms > options_.init.max_tentative_rms ||
                          !(sigma <= options_.init.max_tentative_sigma));
  const NavStatus before =
      state_ == TrackState::kLost || lost_tentative_ ? NavStatus::kFailure : NavStatus::kNotLocalized;
  motion_.AddPose(stamp, T_map_vehicle);
  P_ = cov_vehicle;
  failures_ = 0;
  result_.T_map_vehicle = T_map_vehicle;
  result_.velocity = motion_.Twist(stamp);
  const StatusOptions& s = options_.status;
  NavStatus status = result_.rms <= s.excellent_rms ? NavStatus::kExcellent
                     : result_.rms <= s.good_rms    ? NavStatus::kGood
                                                    : NavStatus::kNormal;
  if (result_.geometry == Geometry::kCollinear) status = NavStatus::kNormal;
  result_.status = tentative ? before : status;
  if (tentative) result_.reason = FailReason::kTentative;
  lost_tentative_ = tentative && before == NavStatus::kFailure;
}

}  // namespace internal

StatusOr<std::unique_ptr<Localizer>> Localizer::Create(const LocalizerOptions& options,
                                                       const ReflectorMap& nav_map,
                                                       const ReflectorMap* init_map,
                                                       const Pose2& T_vehicle_lidar) {
  Status s = options.Validate();
  if (!s.ok()) return s;
  s = internal::CheckMap(nav_map, "navigation map");
  if (!s.ok()) return s;
  if (init_map) {
    s = internal::CheckMap(*init_map, "initialization map");
    if (!s.ok()) return s;
  }
  if (!T_vehicle_lidar.allFinite()) return Status::InvalidInput("the LiDAR mount pose is not finite");
  LocalizerOptions effective = options;
  // The map describes the physical cylinders: its radius is the one the extractor must fit.
  if (nav_map.reflector_radius > 0.0 && std::isfinite(nav_map.reflector_radius)) {
    effective.extraction.reflector_radius = nav_map.reflector_radius;
  }
  return std::unique_ptr<Localizer>(
      new internal::LocalizerImpl(effective, nav_map, init_map, T_vehicle_lidar));
}

}  // namespace reflo
