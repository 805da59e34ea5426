// The localizer's per-scan state machine:
//   not localized (0) --init locks--> tracking (1/2/3, 4 on a missed scan)
//   tracking --max_consecutive_failures misses--> lost (5) --relocalization or init locks--> tracking
// While tracking, a scan is a miss only after gated association, weak-scan
// fusion with the prediction and relocalization near it have all failed; every
// status 0/4/5 result carries its FailReason.
#include "reflo/core/localizer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/LU>

#include "reflo/core/initializer.h"
#include "reflo/core/map_index.h"
#include "reflo/core/matcher.h"
#include "reflo/core/motion_model.h"
#include "reflo/core/pose_solver.h"
#include "reflo/core/prior_fusion.h"
#include "reflo/core/scan_twist.h"
#include "reflo/core/reflector_extractor.h"

namespace reflo {
namespace {

// Matched reflectors closer together than this (RMS about their centroid / line) are degenerate, m.
constexpr double kMinSpread = 0.05;

enum class TrackState { kUninitialized, kTracking, kLost };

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

// Covariance of T_a_c = T_a_b * T_b_c (T_b_c fixed) from that of T_a_b.
Eigen::Matrix3d TransformCovariance(const Eigen::Matrix3d& cov_ab, const Pose2& T_a_b, const Pose2& T_b_c) {
  const double c = std::cos(T_a_b.theta), s = std::sin(T_a_b.theta);
  const double a = T_b_c.x, b = T_b_c.y;
  Eigen::Matrix3d J = Eigen::Matrix3d::Identity();
  J(0, 2) = -s * a - c * b;
  J(1, 2) = c * a - s * b;
  return J * cov_ab * J.transpose();
}

// What one association + solve attempt ended in.
enum class Attempt { kOk, kFewMatches, kWeakGeometry, kRms };

FailReason ReasonOf(Attempt a) {
  switch (a) {
    case Attempt::kOk: return FailReason::kNone;
    case Attempt::kFewMatches: return FailReason::kNoAssociation;
    case Attempt::kWeakGeometry: return FailReason::kWeakGeometry;
    case Attempt::kRms: return FailReason::kRms;
  }
  return FailReason::kNoAssociation;
}

class LocalizerImpl final : public Localizer {
 public:
  LocalizerImpl(const LocalizerOptions& options, const ReflectorMap& nav_map, const ReflectorMap* init_map,
                const Pose2& T_vehicle_lidar)
      : options_(options),
        nav_map_(nav_map),
        T_vehicle_lidar_(T_vehicle_lidar),
        T_lidar_vehicle_(T_vehicle_lidar.inverse()),
        nav_index_(nav_map_, options.matching.grid_cell),
        matcher_(options.matching, &nav_index_, options.extraction.max_detections),
        initializer_(options.init, init_map ? *init_map : nav_map_, options.matching.grid_cell),
        global_initializer_(init_map ? std::make_unique<Initializer>(options.init, nav_map_, options.matching.grid_cell)
                                     : nullptr),
        extractor_(options.extraction),
        motion_(options.motion),
        has_init_map_(init_map != nullptr) {
    const int n = options.extraction.max_detections;
    detections_.reserve(n);
    associations_.reserve(n);
    points_.reserve(n);
    matches_.reserve(n);
    pairs_.reserve(n);
    observations_.reserve(n);
    obs_sigma_range_.reserve(n);
    obs_sigma_bearing_.reserve(n);
    matched_points_.reserve(n);
    timed_.reserve(n);
    result_.detections = &detections_;
    result_.associations = &associations_;
  }

  const LocalizationResult& Process(const Scan& scan) override {
    const double end = scan.EndTime();
    // A scan without a usable clock keeps the previous stamp: never a NaN in the output.
    const double stamp = std::isfinite(end) ? end : result_.stamp;
    extractor_.Extract(scan, &detections_);
    beam_step_ = std::isfinite(scan.angle_increment) ? std::abs(scan.angle_increment) : 0.0;
    associations_.clear();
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

  void AddOdometry(const OdomSample& sample) override { motion_.AddOdometry(sample); }

  void SetPose(const Pose2& T_map_vehicle, double stamp) override {
    if (!T_map_vehicle.allFinite() || !std::isfinite(stamp)) return;
    lost_tentative_ = false;
    motion_.Reset();
    motion_.AddPose(stamp, T_map_vehicle);
    P_ = Eigen::Vector3d(kSetPoseSigmaXy * kSetPoseSigmaXy, kSetPoseSigmaXy * kSetPoseSigmaXy,
                         kSetPoseSigmaTheta * kSetPoseSigmaTheta)
             .asDiagonal();
    state_ = TrackState::kTracking;
    failures_ = 0;
  }

  void RequestReinitialization() override {
    lost_tentative_ = false;
    motion_.Reset();
    state_ = TrackState::kUninitialized;
    failures_ = 0;
  }

 private:
  // A set pose (operator, CAN) is trusted to about this, m / rad.
  static constexpr double kSetPoseSigmaXy = 0.05;
  static constexpr double kSetPoseSigmaTheta = 0.02;
  // Re-de-skew when the fix's yaw rate differs from the one used by more than
  // this (about 6 sigma of a one-interval yaw rate at 20 Hz), rad/s, over
  // intervals up to kMaxRedeskewInterval (a dropped scan or two), s.
  static constexpr double kRedeskewYawRate = 0.02;
  static constexpr double kMaxRedeskewInterval = 0.16;
  // ... or when the yaw acceleration since the history's twist exceeds this, rad/s^2.
  static constexpr double kRedeskewYawAccel = 1.0;
  // The predicted yaw rate's error without acceleration (rad/s), and its lag
  // behind a changing one (s); the floor of the scan's own yaw-rate sigma (rad/s).
  static constexpr double kUsedYawRateSigma = 0.02;
  static constexpr double kYawRateLag = 0.1;
  static constexpr double kScanYawRateSigmaFloor = 0.04;
  // A scan's own yaw rate is used when it is known to this, rad/s.
  static constexpr double kMaxScanYawRateSigma = 0.1;
  // The nominal scan period, for the middle of a scan whose interval spans dropped ones, s.
  static constexpr double kScanPeriod = 0.05;
  // A fix whose scan shows a yaw rate this far from the one it was de-skewed with
  // (and cannot be solved again with it) is refused, rad/s.
  static constexpr double kRedeskewContradiction = 0.3;
  // Yaw-rate offsets tried when a scan matches nothing at the predicted one, rad/s.
  static constexpr int kNumYawRateSteps = 8;
  static constexpr double kYawRateStepSpacing = 0.35;
  static constexpr double kMinYawRateTimeSpread = 0.02;  // s, of a 0.05 s scan
  static constexpr double kMaxYawRateSearchRms = 0.02;   // m
  static constexpr double kYawRateSteps[kNumYawRateSteps] = {-0.35, 0.35, -0.7, 0.7, -1.05, 1.05, -1.4, 1.4};

  void ClearFix() {
    result_.matched = 0;
    result_.rms = 0.0;
    result_.has_covariance = false;
    result_.covariance.setZero();
    result_.geometry = Geometry::kCoincident;
    associations_.clear();
  }

  // The reason when too few detections explain a failure better than `otherwise`.
  FailReason DetectionReason(FailReason otherwise) const {
    if (detections_.empty()) return FailReason::kNoDetections;
    if (static_cast<int>(detections_.size()) < std::min(options_.matching.min_matched, options_.init.min_reflectors)) {
      return FailReason::kFewDetections;
    }
    return otherwise;
  }

  // Detections moved to the scan end by their own beam times.
  void Deskew(double stamp) { DeskewWith(stamp, motion_.DeskewTwist(stamp)); }
  // De-skew with a twist that changes linearly in time: twist at t_ref, accel per second. Each
  // detection uses the twist at the middle of its own interval to the scan end.
  void DeskewVarying(double stamp, const Eigen::Vector3d& twist, double t_ref, const Eigen::Vector3d& accel) {
    points_.clear();
    for (const Detection& d : detections_) {
      const Eigen::Vector3d tw = twist + accel * (0.5 * (d.time + stamp) - t_ref);
      points_.push_back(DeskewToEnd(d.p_lidar, d.time, stamp, tw, T_vehicle_lidar_));
    }
  }
  void DeskewWith(double stamp, const Eigen::Vector3d& twist) {
    points_.clear();
    for (const Detection& d : detections_) {
      points_.push_back(options_.motion.deskew == DeskewMode::kPerBeam
                            ? DeskewToEnd(d.p_lidar, d.time, stamp, twist, T_vehicle_lidar_)
                            : d.p_lidar);
    }
  }

  bool IsJump(const Pose2& T_map_vehicle, const Pose2& T_pred, double dt) const {
    const double dtrans = (T_map_vehicle.translation() - T_pred.translation()).norm();
    const double drot = std::abs(NormalizeAngle(T_map_vehicle.theta - T_pred.theta));
    return dtrans > options_.motion.max_speed * dt + options_.motion.jump_slack_translation ||
           drot > options_.motion.max_yaw_rate * dt + options_.motion.jump_slack_rotation;
  }

  // One scan while tracking: gated association at the prediction; when that
  // fails, a weak scan is fused with the prediction, or the scan relocalizes
  // near it; only when all of that fails is the scan a miss (status 4).
  void Track(double stamp) {
    const double dt = std::max(0.0, stamp - motion_.last_stamp());
    const Pose2 T_pred = motion_.Predict(stamp);
    const PredictionNoise q = motion_.Noise(stamp);
    const Eigen::Matrix3d P_pred =
        P_ + Eigen::Vector3d(q.sigma_xy * q.sigma_xy, q.sigma_xy * q.sigma_xy, q.sigma_theta * q.sigma_theta)
                 .asDiagonal()
                 .toDenseMatrix();
    const Pose2 T_pred_lidar = T_pred * T_vehicle_lidar_;
    const Eigen::Matrix3d P_pred_lidar = TransformCovariance(P_pred, T_pred, T_vehicle_lidar_);
    Deskew(stamp);
    // The gates: the model's uncertainty, and at least the per-scan sigmas
    // inflated with every missed scan and long gap (as before the model knew it).
    const double inflation = (1.0 + failures_) * std::max(1.0, dt / 0.1);
    const double sxy = std::max(options_.matching.prediction_sigma_xy * inflation,
                                std::sqrt(std::max(P_pred_lidar(0, 0), P_pred_lidar(1, 1))));
    const double sth = std::max(options_.matching.prediction_sigma_theta * inflation, std::sqrt(P_pred_lidar(2, 2)));
    Pose2 T_map_vehicle;
    Attempt attempt = Solve(T_pred_lidar, sxy, sth, &T_map_vehicle);
    FailReason reason = ReasonOf(attempt);
    if (attempt == Attempt::kOk) {
      if (IsJump(T_map_vehicle, T_pred, dt)) {
        reason = FailReason::kJump;
      } else if (RedeskewFromFix(stamp, dt, T_pred, motion_.DeskewTwist(stamp), &T_map_vehicle)) {
        Accept(stamp, T_map_vehicle, fix_cov_);
        return;
      } else {
        reason = FailReason::kRms;
        RestoreAttempt(stamp, T_pred, sxy, sth);
      }
    }
    if (SearchYawRate(stamp, dt, T_pred, sxy, sth, &T_map_vehicle)) {
      Accept(stamp, T_map_vehicle, fix_cov_);
      return;
    }
    // A weak scan whose matches agree with a good prediction updates it.
    const bool weak = attempt == Attempt::kWeakGeometry ||
                      (attempt == Attempt::kFewMatches &&
                       static_cast<int>(matches_.size()) >= options_.tracking.fuse_min_matched);
    if (weak && options_.tracking.fuse_weak && PriorIsGood(stamp, P_pred_lidar) &&
        Fuse(stamp, T_pred_lidar, P_pred_lidar)) {
      return;
    }
    // Plenty of detections that do not match where the prediction says: look around it.
    if (options_.tracking.relocalize && static_cast<int>(points_.size()) >= options_.init.min_reflectors) {
      const double radius = std::min(options_.tracking.reloc_max_radius,
                                     options_.tracking.reloc_radius + options_.tracking.reloc_radius_growth * dt);
      const SearchRegion region{T_pred_lidar.translation(), radius};
      const InitResult reloc = NavInitializer().Run(points_, &region);
      if (reloc.outcome == InitOutcome::kLocked) {
        ClearFix();
        const Attempt again = Solve(reloc.T_map_lidar, options_.matching.prediction_sigma_xy,
                                    options_.matching.prediction_sigma_theta, &T_map_vehicle);
        if (again == Attempt::kOk && !IsJump(T_map_vehicle, T_pred, dt)) {
          Accept(stamp, T_map_vehicle, fix_cov_);
          return;
        }
        reason = again == Attempt::kOk ? FailReason::kJump : ReasonOf(again);
      } else if (reloc.outcome == InitOutcome::kAmbiguous) {
        reason = FailReason::kRelocAmbiguous;
      }
    }
    Miss(stamp, T_pred, P_pred, DetectionReason(reason));
  }

  // Without odometry the de-skew twist comes from fixes before this scan and
  // lags a yaw-rate ramp by about 0.1 s: 0.5 rad/s at a corner entry, which
  // turns the scan's first beams by 1 deg. Where the fix just made says the yaw
  // rate changed (its heading against the last fix, or the change since the
  // history's twist), the yaw rate is estimated from this scan's own matches
  // (EstimateScanYawRate) and the scan de-skewed with it and solved again.
  bool RedeskewFromFix(double stamp, double dt, const Pose2& T_pred, const Eigen::Vector3d& used,
                       Pose2* T_map_vehicle) {
    if (options_.motion.deskew != DeskewMode::kPerBeam || !(dt > 0.0) || dt > kMaxRedeskewInterval ||
        motion_.OdometryCovers(stamp, stamp)) {
      return true;
    }
    const double t_mid = stamp - 0.5 * dt;
    Eigen::Vector3d previous;
    double t_previous = 0.0;
    const double between = NormalizeAngle(T_map_vehicle->theta - motion_.last_pose().theta) / dt;
    const double yaw_accel = motion_.HistoryTwistAt(&previous, &t_previous) && t_mid - t_previous > 0.02
                                 ? (between - previous.z()) / (t_mid - t_previous)
                                 : 0.0;
    // The yaw rate changing: the scan's own yaw rate is worth its cost (~20 us).
    if (std::abs(between - used.z()) < kRedeskewYawRate && std::abs(yaw_accel) < kRedeskewYawAccel) return true;
    timed_.clear();
    for (const Match& m : matches_) {
      const Detection& d = detections_[m.detection];
      timed_.push_back(TimedMatch{d.p_lidar, d.time, nav_index_.point(m.map_index)});
    }
    // The scan's own yaw rate and acceleration (the fitted one as its prior)...
    const double t_ref = stamp - 0.5 * std::min(dt, kScanPeriod);
    ScanTwistResult scan_twist;
    if (!EstimateScanYawRate(timed_.data(), static_cast<int>(timed_.size()), stamp, t_ref, motion_.yaw_accel(), used,
                             *T_map_vehicle * T_vehicle_lidar_, T_vehicle_lidar_, options_.refinement.sigma_range,
                             &scan_twist) ||
        !(scan_twist.sigma_yaw_rate <= kMaxScanYawRateSigma)) {
      return true;
    }
    // ... weighed against the one used, whose error grows with the yaw
    // acceleration (it lags by about 0.1 s). The scan's is biased by a few
    // 0.01 rad/s (centres of a turning scan), so its sigma has a floor: in a
    // steady turn the one used wins (uturn_survey: -0.82..-0.94 rad/s from the
    // scans where -0.80 was true and used).
    const double accel_seen = std::max(std::abs(motion_.yaw_accel()), std::abs(yaw_accel));
    const double var_used = kUsedYawRateSigma * kUsedYawRateSigma + std::pow(kYawRateLag * accel_seen, 2);
    const double var_scan = std::pow(std::max(scan_twist.sigma_yaw_rate, kScanYawRateSigmaFloor), 2);
    const double w_scan = var_used / (var_used + var_scan);
    const double yaw_rate = used.z() + w_scan * (scan_twist.yaw_rate - used.z());
    const double accel = w_scan * scan_twist.yaw_accel + (1.0 - w_scan) * motion_.yaw_accel();
    if (std::abs(yaw_rate - used.z()) < kRedeskewYawRate) return true;
    DeskewVarying(stamp, Eigen::Vector3d(used.x(), used.y(), yaw_rate), t_ref, Eigen::Vector3d(0.0, 0.0, accel));
    // Solved again from the scan-twist pose, which goes with this de-skew (the
    // first fix of a badly bent scan can be degrees off, beyond the gates).
    const Pose2 T_start = w_scan > 0.5 ? scan_twist.T_map_lidar : *T_map_vehicle * T_vehicle_lidar_;
    Pose2 T_again;
    if (Solve(T_start, options_.matching.prediction_sigma_xy, options_.matching.prediction_sigma_theta, &T_again) ==
            Attempt::kOk &&
        !IsJump(T_again, T_pred, dt)) {
      *T_map_vehicle = T_again;
      return true;
    }
    // The scan's own yaw rate contradicts the one the first fix was made with:
    // that fix is bent, not a pose to report (a 1.2 rad/s step gave one 1.9 deg off).
    if (std::abs(yaw_rate - used.z()) > kRedeskewContradiction) {
      ClearFix();
      return false;
    }
    // The first solve stands (its result fields are restored by solving it again).
    DeskewWith(stamp, used);
    Solve(*T_map_vehicle * T_vehicle_lidar_, options_.matching.prediction_sigma_xy,
          options_.matching.prediction_sigma_theta, T_map_vehicle);
    return true;
  }

  // s between the first and the last matched detection of the scan.
  double MatchedTimeSpread() const {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Match& m : matches_) {
      lo = std::min(lo, detections_[m.detection].time);
      hi = std::max(hi, detections_[m.detection].time);
    }
    return hi > lo ? hi - lo : 0.0;
  }

  // The points and matches of the attempt at the prediction, for the fusion and relocalization after it.
  void RestoreAttempt(double stamp, const Pose2& T_pred, double sxy, double sth) {
    ClearFix();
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
  bool SearchYawRate(double stamp, double dt, const Pose2& T_pred, double sxy, double sth, Pose2* T_map_vehicle) {
    if (options_.motion.deskew != DeskewMode::kPerBeam || !(dt > 0.0) || dt > kMaxRedeskewInterval ||
        motion_.OdometryCovers(motion_.last_stamp(), stamp) || static_cast<int>(detections_.size()) < options_.matching.min_matched) {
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
    if (!RedeskewFromFix(stamp, dt, T_pred, twist, T_map_vehicle)) {
      RestoreAttempt(stamp, T_pred, sxy, sth);
      return false;
    }
    return true;
  }

  void Miss(double stamp, const Pose2& T_pred, const Eigen::Matrix3d& P_pred, FailReason reason) {
    ClearFix();
    ++failures_;
    result_.T_map_vehicle = T_pred;
    result_.velocity = motion_.Twist(stamp);
    result_.reason = reason;
    if (failures_ >= options_.status.max_consecutive_failures) {
      // Lost: re-initialize, but keep the motion (it decays) for the de-skew and the coasting pose.
      state_ = TrackState::kLost;
      P_ = P_pred;
      result_.status = NavStatus::kFailure;
    } else {
      result_.status = NavStatus::kMismatch;
    }
  }

  bool PriorIsGood(double stamp, const Eigen::Matrix3d& P_lidar) const {
    if (!motion_.HasVelocity(stamp)) return false;
    const double sigma = std::sqrt(std::max(0.0, P_lidar(0, 0) + P_lidar(1, 1)));
    return sigma <= options_.tracking.fuse_max_prior_sigma;
  }

  // Fuses matches_ with the prediction. True when the result is consistent
  // with both (then the result is filled: status 3 within the sigma gate,
  // else 4 with reason weak_geometry, and the track follows the fused pose).
  bool Fuse(double stamp, const Pose2& T_pred_lidar, const Eigen::Matrix3d& P_pred_lidar) {
    BuildObservations();
    // A reflector hit by one or two beams may be partly hidden (a wall edge, a
    // door frame): its centre can then be off by up to a radius across the beam,
    // and that bias repeats scan after scan, so the fusion, which would average
    // it as noise, gets it as bearing noise up front.
    for (size_t k = 0; k < observations_.size(); ++k) {
      if (detections_[matches_[k].detection].num_beams <= 2) {
        obs_sigma_bearing_[k] = std::hypot(obs_sigma_bearing_[k], 0.5 * reflector_radius_ / std::max(0.1, observations_[k].range));
      }
    }
    FusionResult f;
    if (FusePoseWithPrior(observations_.data(), obs_sigma_range_.data(), obs_sigma_bearing_.data(),
                          static_cast<int>(observations_.size()), T_pred_lidar, P_pred_lidar, options_.refinement,
                          &f) != SolveStatus::kOk) {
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
    const double sigma = std::sqrt(std::max(0.0, f.covariance(0, 0) + f.covariance(1, 1)));
    if (sigma <= options_.tracking.fuse_max_position_sigma &&
        std::sqrt(std::max(0.0, f.covariance(2, 2))) <= options_.tracking.fuse_max_heading_sigma) {
      Accept(stamp, T_map_vehicle, cov_vehicle);  // kCollinear caps it at status 3
      return true;
    }
    // Consistent but not certain enough to report: the track follows it, the scan is status 4.
    motion_.AddPose(stamp, T_map_vehicle);
    P_ = cov_vehicle;
    result_.T_map_vehicle = T_map_vehicle;
    result_.velocity = motion_.Twist(stamp);
    result_.status = NavStatus::kMismatch;
    result_.reason = FailReason::kWeakGeometry;
    return true;
  }

  Initializer& NavInitializer() { return global_initializer_ ? *global_initializer_ : initializer_; }

  void Initialize(double stamp) {
    Deskew(stamp);  // the odometry's or the decaying last motion; zero before the first fix
    // First initialization: the initialization map (SORLA's workflow), then the
    // whole navigation map. Lost: near the coasting pose, then the whole navigation map.
    InitResult init;
    bool from_init_map = false;
    const bool lost = state_ == TrackState::kLost;
    // A lost track's pose is too stale to narrow the search: in a regular layout
    // a region around it can hold a shifted constellation and not the true one
    // (measured in the recovery scenario: a 3 m alias). Lost means global.
    const Pose2 T_coast = lost && motion_.has_pose() ? motion_.Predict(stamp) : Pose2();
    if (!lost || !global_initializer_) {
      init = initializer_.Run(points_);
      from_init_map = has_init_map_ && !lost;
    }
    if (init.outcome != InitOutcome::kLocked && global_initializer_) {
      init = global_initializer_->Run(points_);
      from_init_map = false;
    }
    FailReason reason = init.outcome == InitOutcome::kAmbiguous   ? FailReason::kInitAmbiguous
                        : init.outcome == InitOutcome::kNoHypothesis ? FailReason::kInitNoHypothesis
                                                                     : FailReason::kFewDetections;
    if (init.outcome == InitOutcome::kLocked) {
      Pose2 T_map_vehicle;
      const Attempt attempt = Solve(init.T_map_lidar, options_.matching.prediction_sigma_xy,
                                    options_.matching.prediction_sigma_theta, &T_map_vehicle);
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
        motion_.Reset(/*carry_velocity=*/true);
        failures_ = 0;
        lost_tentative_ = lost;
        state_ = TrackState::kTracking;
        Accept(stamp, T_map_vehicle, cov);
        return;
      }
      reason = ReasonOf(attempt);
    }
    ClearFix();
    result_.reason = DetectionReason(reason);
    if (lost) {
      result_.status = NavStatus::kFailure;
      result_.T_map_vehicle = motion_.has_pose() ? T_coast : Pose2();
      result_.velocity = motion_.Twist(stamp);
    } else {
      result_.status = NavStatus::kNotLocalized;
      result_.T_map_vehicle = Pose2();
      result_.velocity.setZero();
    }
  }

  void Accept(double stamp, const Pose2& T_map_vehicle, const Eigen::Matrix3d& cov_vehicle) {
    // Before the velocity is known the scan cannot be de-skewed, and a weak
    // geometry hides the resulting error from the rms (corridor_exit, seed 3:
    // a first fix after 15 s blind 119 mm off at rms 7.6 mm).
    const double sigma = std::sqrt(std::max(0.0, cov_vehicle(0, 0) + cov_vehicle(1, 1)));
    const bool tentative = !motion_.HasVelocity(stamp) &&
                           (result_.rms > options_.init.max_tentative_rms ||
                            !(sigma <= options_.init.max_tentative_sigma));
    const NavStatus before = state_ == TrackState::kLost || lost_tentative_ ? NavStatus::kFailure
                                                                            : NavStatus::kNotLocalized;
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

  // Associates points_ around the LiDAR pose guess (gates from sxy / sth on the
  // first round, the per-scan sigmas after), solves, and fills the result's
  // matched/rms/covariance/associations and fix_cov_ on kOk.
  Attempt Solve(const Pose2& T_guess, double sxy, double sth, Pose2* T_map_vehicle) {
    Pose2 T = T_guess;
    double rms = 0.0;
    for (int it = 0; it < options_.matching.iterations; ++it) {
      if (it == 0) {
        matcher_.AssociateWithSigma(points_, T, sxy, sth, &matches_);
      } else {
        matcher_.Associate(points_, T, 1.0, &matches_);
      }
      if (static_cast<int>(matches_.size()) < options_.matching.min_matched) return Attempt::kFewMatches;
      if (!SolvePairs(&T, &rms)) return Attempt::kWeakGeometry;
    }
    // Drop the worst match while its residual is implausible and enough remain.
    for (int k = 0; k < options_.matching.max_outliers &&
                    static_cast<int>(matches_.size()) > options_.matching.min_matched;
         ++k) {
      int worst = -1;
      double worst_residual = options_.matching.outlier_residual;
      for (size_t j = 0; j < matches_.size(); ++j) {
        const double res = (T * points_[matches_[j].detection] - nav_index_.point(matches_[j].map_index)).norm();
        if (res > worst_residual) {
          worst_residual = res;
          worst = static_cast<int>(j);
        }
      }
      if (worst < 0) break;
      matches_.erase(matches_.begin() + worst);
      if (!SolvePairs(&T, &rms)) return Attempt::kWeakGeometry;
    }
    matched_points_.clear();
    for (const Match& m : matches_) matched_points_.push_back(nav_index_.point(m.map_index));
    const Geometry geometry = ClassifyGeometry(matched_points_.data(), static_cast<int>(matched_points_.size()), kMinSpread);
    if (geometry == Geometry::kCoincident || geometry == Geometry::kTwoPoints) return Attempt::kWeakGeometry;
    const double fallback_sigma = std::max(rms, options_.refinement.sigma_range);
    Eigen::Matrix3d cov_lidar = Eigen::Vector3d(fallback_sigma * fallback_sigma, fallback_sigma * fallback_sigma,
                                                options_.matching.prediction_sigma_theta *
                                                    options_.matching.prediction_sigma_theta)
                                    .asDiagonal();
    if (options_.solve.method == SolveMethod::kSvdGaussNewton) {
      BuildObservations();
      Pose2 T_gn = T;
      Eigen::Matrix3d cov;
      double rms_gn = 0.0;
      if (RefinePoseRangeBearing(observations_.data(), static_cast<int>(observations_.size()), options_.refinement,
                                 &T_gn, &cov, &rms_gn) == SolveStatus::kOk &&
          T_gn.allFinite() && cov.allFinite()) {
        T = T_gn;
        rms = rms_gn;
        result_.has_covariance = true;
        result_.covariance = TransformCovariance(cov, T, T_lidar_vehicle_);
        cov_lidar = HonestCovariance(T, rms);
        const double sigma = std::sqrt(std::max(0.0, cov_lidar(0, 0) + cov_lidar(1, 1)));
        if (!(sigma <= options_.status.max_position_sigma)) return Attempt::kWeakGeometry;
      }
    }
    if (!(rms <= options_.status.normal_rms) || !T.allFinite()) return Attempt::kRms;
    FillAssociations(T);
    result_.matched = static_cast<int>(matches_.size());
    result_.rms = rms;
    result_.geometry = geometry;
    fix_cov_ = TransformCovariance(cov_lidar, T, T_lidar_vehicle_);
    *T_map_vehicle = T * T_lidar_vehicle_;
    return Attempt::kOk;
  }

  // SVD pose of the current matches_ from *T; false when the solve fails.
  bool SolvePairs(Pose2* T, double* rms) {
    pairs_.clear();
    for (const Match& m : matches_) pairs_.push_back(PointPair{points_[m.detection], nav_index_.point(m.map_index), 1.0});
    Pose2 T_new = *T;
    if (SolveRigid2D(pairs_.data(), static_cast<int>(pairs_.size()), &T_new, rms) != SolveStatus::kOk) return false;
    *T = T_new;
    return true;
  }

  void FillAssociations(const Pose2& T_map_lidar) {
    associations_.clear();
    for (const Match& m : matches_) {
      Association a;
      a.detection = m.detection;
      a.map_index = m.map_index;
      a.map_id = nav_map_.reflectors[m.map_index].id;
      a.residual = (T_map_lidar * points_[m.detection] - nav_index_.point(m.map_index)).norm();
      associations_.push_back(a);
    }
  }

  // observations_ (range/bearing of matches_) with each detection's own noise:
  // a reflector only one or two beams wide has its bearing quantised to the
  // beam (uniform over a step: step / sqrt(12)) and, as the hit point may lie
  // anywhere on the cylinder's front, its range uncertain by ~R/2.
  void BuildObservations() {
    observations_.clear();
    obs_sigma_range_.clear();
    obs_sigma_bearing_.clear();
    for (const Match& m : matches_) {
      const Eigen::Vector2d& p = points_[m.detection];
      observations_.push_back(RangeBearing{nav_index_.point(m.map_index), p.norm(), std::atan2(p.y(), p.x())});
      const Detection& d = detections_[m.detection];
      const double quantisation = beam_step_ / std::sqrt(12.0) / std::max(1, d.num_beams);
      obs_sigma_bearing_.push_back(std::hypot(options_.refinement.sigma_bearing, quantisation));
      obs_sigma_range_.push_back(d.num_beams <= 2 ? std::hypot(options_.refinement.sigma_range, 0.5 * reflector_radius_)
                                                  : options_.refinement.sigma_range);
    }
  }

  // Covariance of T_map_lidar for the matched observations (BuildObservations'
  // noise), scaled up when the residuals are larger than the range noise.
  Eigen::Matrix3d HonestCovariance(const Pose2& T_map_lidar, double rms) const {
    Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
    GaussNewtonOptions gn = options_.refinement;
    for (size_t k = 0; k < observations_.size(); ++k) {
      gn.sigma_bearing = obs_sigma_bearing_[k];
      gn.sigma_range = obs_sigma_range_[k];
      Eigen::Vector2d r;
      Eigen::Matrix<double, 2, 3> J;
      if (RangeBearingResidual(observations_[k], T_map_lidar, gn, &r, &J)) info += J.transpose() * J;
    }
    const double scale = std::max(1.0, rms / options_.refinement.sigma_range);
    const Eigen::Matrix3d cov = info.inverse() * (scale * scale);
    return cov.allFinite() ? cov : Eigen::Matrix3d::Identity() * std::numeric_limits<double>::infinity();
  }

  const LocalizerOptions options_;
  const ReflectorMap nav_map_;
  const Pose2 T_vehicle_lidar_;
  const Pose2 T_lidar_vehicle_;
  MapIndex nav_index_;
  NavigationMatcher matcher_;
  Initializer initializer_;                          // the initialization map (or the navigation map)
  std::unique_ptr<Initializer> global_initializer_;  // the whole navigation map, when an init map is separate
  ReflectorExtractor extractor_;
  MotionModel motion_;
  const bool has_init_map_;
  TrackState state_ = TrackState::kUninitialized;
  int failures_ = 0;
  bool lost_tentative_ = false;  // tracking again after status 5, but not confirmed yet
  double beam_step_ = 0.0;  // rad, |angle_increment| of the current scan
  const double reflector_radius_ = options_.extraction.reflector_radius;  // m
  // Covariance of the track's last pose (T_map_vehicle: x, y, theta), and of the last solved fix.
  Eigen::Matrix3d P_ = Eigen::Matrix3d::Identity() * 1e-4;
  Eigen::Matrix3d fix_cov_ = Eigen::Matrix3d::Identity() * 1e-4;
  LocalizationResult result_;
  std::vector<Detection> detections_;
  std::vector<Association> associations_;
  std::vector<Eigen::Vector2d> points_;  // detections in the LiDAR frame at the scan end
  std::vector<Match> matches_;
  std::vector<PointPair> pairs_;
  std::vector<RangeBearing> observations_;
  std::vector<double> obs_sigma_range_;    // m, per observation
  std::vector<double> obs_sigma_bearing_;  // rad, per observation
  std::vector<Eigen::Vector2d> matched_points_;
  std::vector<TimedMatch> timed_;  // matches_ as measured, for the scan's own yaw rate
};

}  // namespace

StatusOr<std::unique_ptr<Localizer>> Localizer::Create(const LocalizerOptions& options, const ReflectorMap& nav_map,
                                                       const ReflectorMap* init_map, const Pose2& T_vehicle_lidar) {
  Status s = options.Validate();
  if (!s.ok()) return s;
  s = CheckMap(nav_map, "navigation map");
  if (!s.ok()) return s;
  if (init_map) {
    s = CheckMap(*init_map, "initialization map");
    if (!s.ok()) return s;
  }
  if (!T_vehicle_lidar.allFinite()) return Status::InvalidInput("the LiDAR mount pose is not finite");
  LocalizerOptions effective = options;
  // The map describes the physical cylinders: its radius is the one the extractor must fit.
  if (nav_map.reflector_radius > 0.0 && std::isfinite(nav_map.reflector_radius)) {
    effective.extraction.reflector_radius = nav_map.reflector_radius;
  }
  return std::unique_ptr<Localizer>(new LocalizerImpl(effective, nav_map, init_map, T_vehicle_lidar));
}

}  // namespace reflo
