// The localizer's implementation, shared by its five files:
//   localizer.cc          the per-scan state machine: initialization, acceptance, status and reason
//   localizer_track.cc    a scan while tracking: gated association, weak-scan fusion, relocalization
//   localizer_yaw_rate.cc de-skew, the scan's own yaw rate, the yaw-rate search
//   localizer_solve.cc    association + SVD / Gauss-Newton solve, observation noise and covariance
//   localizer_window.cc   re-acquisition from a window of refused initialization scans
// Internal to reflo_core: the public seam is reflo/core/localizer.h.
#ifndef REFLO_SRC_CORE_LOCALIZER_IMPL_H_
#define REFLO_SRC_CORE_LOCALIZER_IMPL_H_

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <memory>
#include <optional>
#include <vector>

#include "reflo/core/initializer.h"
#include "reflo/core/localizer.h"
#include "reflo/core/map_index.h"
#include "reflo/core/matcher.h"
#include "reflo/core/motion_model.h"
#include "reflo/core/pose_solver.h"
#include "reflo/core/prior_fusion.h"
#include "reflo/core/reflector_extractor.h"
#include "reflo/core/scan_twist.h"

namespace reflo::internal {

// Matched reflectors closer together than this (RMS about their centroid / line) are degenerate, m.
constexpr double kMinSpread = 0.05;

enum class TrackState { kUninitialized, kTracking, kLost };

// What one association + solve attempt ended in.
// kPoorFit: a geometry the gate would pass, failed by residuals that widen
// it (a bent scan); the fix is returned for the re-de-skew to try.
enum class Attempt { kOk, kFewMatches, kWeakGeometry, kPoorFit, kRms };

FailReason ReasonOf(Attempt a);

// Covariance of T_a_c = T_a_b * T_b_c (T_b_c fixed) from that of T_a_b.
Eigen::Matrix3d TransformCovariance(const Eigen::Matrix3d& cov_ab, const Pose2& T_a_b, const Pose2& T_b_c);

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
        global_initializer_(
            init_map ? std::make_unique<Initializer>(options.init, nav_map_, options.matching.grid_cell)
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
    window_.reserve(kMaxWindowMatches + n);
    near_.reserve(nav_index_.size());
    result_.detections = &detections_;
    result_.associations = &associations_;
  }

  const LocalizationResult& Process(const Scan& scan) override;

  void AddOdometry(const OdomSample& sample) override { motion_.AddOdometry(sample); }

  void SetPose(const Pose2& T_map_vehicle, double stamp) override;

  void RequestReinitialization() override;

 private:
  // A set pose (operator, CAN) is trusted to about this, m / rad.
  static constexpr double kSetPoseSigmaXy = 0.05;
  static constexpr double kSetPoseSigmaTheta = 0.02;
  // Re-de-skew when the weighed yaw rate differs from the one used by more
  // than this (about 3 sigma of a one-interval yaw rate at 20 Hz, 0.006
  // rad/s), rad/s, over intervals up to kMaxRedeskewInterval (a dropped scan
  // or two), s.
  static constexpr double kRedeskewYawRate = 0.02;
  static constexpr double kMaxRedeskewInterval = 0.16;
  // The scan's own yaw rate is estimated when the fix's differs from the one
  // used by kRedeskewYawRate, or a yaw acceleration over this is seen or
  // modelled, rad/s^2.
  static constexpr double kRedeskewYawAccel = 1.0;
  // ... and always while turning faster than this, rad/s.
  static constexpr double kTurningYawRate = 0.1;
  // The predicted yaw rate's error without acceleration (rad/s), and its lag
  // behind a changing one (s); the floor of the scan's own yaw-rate sigma (rad/s).
  static constexpr double kUsedYawRateSigma = 0.02;
  static constexpr double kYawRateLag = 0.1;
  static constexpr double kScanYawRateSigmaFloor = 0.04;
  // A scan's own yaw rate is used when it is known to this, rad/s (with each
  // centre's own noise, 5 matches in an S-bend give 0.11).
  static constexpr double kMaxScanYawRateSigma = 0.25;
  // Sigmas beyond which the scan's yaw rate replaces the one used (a ramp's
  // onset, where the one used is still the old rate).
  static constexpr double kYawRateGate = 2.5;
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
  // A scan's own twist is used when its speed is known to this (1-sigma, m/s:
  // backing out of the recovery corridor, 0.5-0.8 with the estimate within
  // 0.2 of the true 2 m/s; unobservable ones are about 2), from this many matches.
  static constexpr double kMaxScanTwistSpeedSigma = 1.0;
  static constexpr int kMinScanTwistMatches = 4;
  // ... and when it differs from the one the scan was de-skewed with by more
  // than this many sigmas (Mahalanobis, all three components).
  static constexpr double kScanTwistGate = 3.0;

  // Initialization hypotheses kept for CandidateTwist: at most this many, s apart at most, at least
  // this many over at least this span (s); the floors of its sigmas (m/s, rad/s).
  static constexpr int kMaxCandidates = 6;
  static constexpr double kMaxCandidateGap = 0.16;
  static constexpr int kMinCandidates = 3;
  static constexpr double kMinCandidateSpan = 0.095;
  static constexpr double kCandidateSpeedSigmaFloor = 0.1;
  static constexpr double kCandidateYawRateSigmaFloor = 0.03;
  // The range error of a one- or two-beam centre in reflector radii: R/2
  // where it may repeat from scan to scan, its RMS over a hit uniform across
  // the cylinder, R sqrt(5/3 - pi/2) = 0.31 R, where scans average it.
  static constexpr double kRepeatingRangeRadii = 0.5;
  static constexpr double kAveragedRangeRadii = 0.3096;
  // The window of refused scans solved together (WindowFix): at most this
  // many scans (tracking.window_scans is validated against it) and matches,
  // at least this many scans over kMinCandidateSpan.
  static constexpr int kMaxWindowScans = 8;
  static constexpr int kMaxWindowMatches = 128;
  static constexpr int kMinWindowScans = 3;

  void ClearFix();

  // The reason when too few detections explain a failure better than `otherwise`.
  FailReason DetectionReason(FailReason otherwise) const;

  // Detections moved to the scan end by their own beam times.
  void Deskew(double stamp) { DeskewWith(stamp, motion_.DeskewTwist(stamp)); }
  // De-skew with a twist that changes linearly in time: twist at t_ref, accel per second. Each
  // detection uses the twist at the middle of its own interval to the scan end.
  void DeskewVarying(double stamp, const Eigen::Vector3d& twist, double t_ref, const Eigen::Vector3d& accel);
  void DeskewWith(double stamp, const Eigen::Vector3d& twist);

  bool IsJump(const Pose2& T_map_vehicle, const Pose2& T_pred, double dt) const;

  // One scan while tracking: gated association at the prediction; when that
  // fails, a weak scan is fused with the prediction, or the scan relocalizes
  // near it; only when all of that fails is the scan a miss (status 4).
  void Track(double stamp);
  // The attempts of Track at a prediction (gates sxy / sth, relocalization
  // within reloc_radius, weak scans fused with a prior up to max_prior_sigma,
  // gated matches refused when AliasWithin(alias_radius)): true when the scan
  // was accepted (a fix, or a fused weak scan); else *reason says why not.
  bool TrackAt(double stamp, double dt, const Pose2& T_pred, const Eigen::Matrix3d& P_pred_lidar, double sxy,
               double sth, double reloc_radius, double max_prior_sigma, double alias_radius,
               FailReason* reason);
  // P_ grown by the prediction noise to stamp (vehicle frame).
  Eigen::Matrix3d PredictedCovariance(double stamp) const;
  // Lost with odometry since the last fix: Track's attempts at the
  // dead-reckoned pose while its sigma is within tracking.dead_reckoning_max_sigma.
  // True when the scan was accepted (the state is then tracking again).
  bool TrackDeadReckoned(double stamp);
  // True when shifting the matched reflectors by up to radius (m) lands
  // max(2, matched - matching.max_outliers) of them on other map reflectors
  // (within matching.max_gate): a regular layout's alias that an association
  // at a prediction that uncertain could have chosen instead.
  bool AliasWithin(double radius);

  // Without odometry the de-skew twist comes from fixes before this scan and
  // lags a yaw-rate ramp by about 0.1 s: 0.5 rad/s at a corner entry, which
  // turns the scan's first beams by 1 deg. The yaw rate is estimated from this
  // scan's own matches (EstimateScanYawRate), weighed against the one used,
  // and where they differ the scan is de-skewed with it and solved again
  // (kSolvedAgain, *T_map_vehicle replaced). kKept: the first fix stands.
  // kBent: the scan's rate contradicts that fix, which must not be reported.
  enum class Redeskew { kKept, kSolvedAgain, kBent };
  Redeskew RedeskewFromFix(double stamp, double dt, const Pose2& T_pred, const Eigen::Vector3d& used,
                           Pose2* T_map_vehicle);

  // A fix made without a measured velocity (the first, or the first after a
  // blind stretch) from a scan bent by the vehicle's motion: the scan's own
  // twist (EstimateScanTwist) de-skews it and it is solved again. *attempt and
  // *T_map_vehicle are the first solve's on entry, the better of the two on
  // return; the twist is returned when the second won.
  // prior: the twist the recent initialization hypotheses moved with
  // (CandidateTwist), when there is one; else a weak prior about the de-skew twist.
  struct TwistPrior {
    Eigen::Vector3d twist = Eigen::Vector3d::Zero();
    Eigen::Vector3d sigma = Eigen::Vector3d::Zero();
  };
  std::optional<Eigen::Vector3d> SolveWithScanTwist(double stamp, const Pose2& T_init_lidar, const TwistPrior* prior,
                                                    Attempt* attempt, Pose2* T_map_vehicle);

  // While initialization locks on scans whose fixes are refused (weak
  // geometry, a bent scan), their hypotheses are kept: successive ones share
  // the bias that the unknown motion bends into each scan, so their
  // differences measure that motion. Backing straight at 1.5 m/s with the
  // reflectors symmetric about the scan's seam bends a scan as a yaw rate
  // would, and the scan's own twist cannot tell the two apart
  // (corridor_exit's reverse leg: speed sigma about 2 m/s).
  void AddInitCandidate(double stamp, const Pose2& T_map_vehicle);
  void ClearInitCandidates() {
    num_candidates_ = 0;
    num_held_ = 0;
    follow_window_ = false;
    ClearWindow();
  }
  // In a regular layout a few far reflectors fit positions one pitch apart
  // equally well, and initialization refuses the scan as ambiguous (recovery
  // seed 4: the first 4 scans back in view, 0.30 s to the lock). Such scans
  // are held; when a chain of refused hypotheses starts, each held scan, newest
  // first, is associated within reach of the next one's pose (a fraction of
  // the pitch) and, when every match is explained, joins the window ahead of
  // it. Not the chain: their SVD poses from 3-4 far reflectors would bend the
  // twist it measures. JoinHeldScans: true when any joined.
  void HoldAmbiguous(double stamp);
  bool JoinHeldScans(double stamp, const Pose2& T_init_lidar);
  // The mean twist of the kept hypotheses (at least kMinCandidates over
  // kMinCandidateSpan) with its sigma from their scatter; false without.
  // The newest must be at most kMaxCandidateGap before stamp.
  bool CandidateTwist(double stamp, TwistPrior* prior) const;
  // The scan-twist fit's prior sigma where nothing better is known: a third
  // of the fastest motion (m/s, m/s, rad/s).
  Eigen::Vector3d WeakTwistSigma() const {
    const MotionOptions& mo = options_.motion;
    return Eigen::Vector3d(mo.max_speed / 3.0, mo.max_speed / 3.0, mo.max_yaw_rate / 3.0);
  }

  // A refused initialization fix alone is too uncertain to report: 4
  // reflectors at 15-16.5 m, one beam each, give a sigma of 40-60 mm across
  // the drive, and 0.1 m of unknown motion bends the scan. The matches of the
  // last few such scans, each detection at its own beam time, are solved
  // together for the pose at this scan's end and one twist over the window
  // (EstimateScanTwist): the hit offsets on the cylinders change from scan to
  // scan, so the window averages them (each centre's range error is then
  // taken at its RMS over a uniform hit, 0.31 R, not the R/2 kept for a bias
  // that may repeat), and the twist it measures de-skews every scan. Reported
  // within the fixes' sigma gate (status.max_position_sigma) and the fused
  // poses' heading gate (tracking.fuse_max_heading_sigma), status 3 at best.
  // AddToWindow: this scan's matches at the initialization pose T_init_lidar
  // (the window starts afresh when the candidates did).
  void AddToWindow(double stamp, const Pose2& T_init_lidar, bool afresh);
  void ClearWindow() {
    window_scans_ = 0;
    window_.clear();
  }
  // True with the pose, its covariance (vehicle frame), the twist and the rms (m) when the
  // window gives a fix.
  bool WindowFix(double stamp, const Pose2& T_guess_lidar, Pose2* T_map_vehicle, Eigen::Matrix3d* cov_vehicle,
                 Eigen::Vector3d* twist, double* rms);

  // timed_: matches_ as measured, for the scan's own yaw rate or twist (range_radii: CentreSigmas').
  void BuildTimedMatches(double range_radii = kRepeatingRangeRadii);

  // s between the first and the last matched detection of the scan.
  double MatchedTimeSpread() const;

  // The points and matches of the attempt at the prediction, for the fusion and relocalization after it.
  void RestoreAttempt(double stamp, const Pose2& T_pred, double sxy, double sth);

  // Without odometry a yaw rate that reverses (an S-bend) or a dropped scan in
  // a corner leaves the predicted yaw rate 1 rad/s off: the prediction is then
  // degrees off and the scan itself bent by the wrong de-skew, so neither the
  // gates nor a relocalization can match it. Trying a few yaw rates around the
  // predicted one, each with its own prediction and de-skew, finds the one the
  // scan agrees with. The best fix (most matches, then lowest rms) is kept.
  bool SearchYawRate(double stamp, double dt, const Pose2& T_pred, double sxy, double sth,
                     Pose2* T_map_vehicle);

  void Miss(double stamp, const Pose2& T_pred, FailReason reason);

  // True when the prediction has a measured velocity and its position 1-sigma is at most max_sigma.
  bool PriorIsGood(double stamp, const Eigen::Matrix3d& P_lidar, double max_sigma) const;

  // Fuses matches_ with the prediction. True when the result is consistent
  // with both (then the result is filled: status 3 within the sigma gate,
  // else 4 with reason weak_geometry, and the track follows the fused pose).
  bool Fuse(double stamp, const Pose2& T_pred_lidar, const Eigen::Matrix3d& P_pred_lidar);

  Initializer& NavInitializer() { return global_initializer_ ? *global_initializer_ : initializer_; }

  void Initialize(double stamp);

  // The first fix after initialization or a lost track: the motion model
  // keeps its decaying velocity, seeded with the twist the scans measured
  // of themselves when there is one; then Accept.
  // from_window: the fix is WindowFix's, whose window then follows the track.
  void StartTracking(double stamp, const Pose2& T_map_vehicle, const Eigen::Matrix3d& cov_vehicle,
                     const std::optional<Eigen::Vector3d>& twist, bool from_window);
  // The result fields of a window's fix (status 3 at best).
  void FillWindowResult(const Pose2& T_map_vehicle, const Eigen::Matrix3d& cov_vehicle, double rms);
  // After a window's fix, a weak scan the fusion cannot report (sigma over
  // tracking.fuse_max_position_sigma) joins the window, which is solved again
  // and reported within the window's own gates: the scans right after a
  // window's fix are as weak as those it was made of, and the window has
  // more of them than the fusion's prior (else the lock flickers to status 4).
  // Ends with the first scan reported otherwise, or a miss.
  bool FollowWindow(double stamp, const Pose2& T_map_lidar);
  void StopFollowingWindow() {
    if (follow_window_) ClearInitCandidates();
  }
  // twist_measured: the fix solved for its own twist over several scans
  // (WindowFix), so it is no tentative first fix of an unknown motion.
  void Accept(double stamp, const Pose2& T_map_vehicle, const Eigen::Matrix3d& cov_vehicle,
              bool twist_measured = false);

  // Associates points_ around the LiDAR pose guess (gates from sxy / sth on the
  // first round, the per-scan sigmas after), solves, and fills the result's
  // matched/rms/covariance/associations and fix_cov_ on kOk.
  Attempt Solve(const Pose2& T_guess, double sxy, double sth, Pose2* T_map_vehicle);

  // SVD pose of the current matches_ of `points` (a scan's detections in the
  // LiDAR frame, points_ unless said) from *T; false when the solve fails.
  bool SolvePairs(Pose2* T, double* rms) { return SolvePairs(points_, T, rms); }
  bool SolvePairs(const std::vector<Eigen::Vector2d>& points, Pose2* T, double* rms);

  void FillAssociations(const Pose2& T_map_lidar);

  // observations_ (range/bearing of matches_) with each detection's own noise:
  // a reflector only one or two beams wide has its bearing quantised to the
  // beam (uniform over a step: step / sqrt(12)) and, as the hit point may lie
  // anywhere on the cylinder's front, its range uncertain by ~R/2.
  void BuildObservations();
  // 1-sigma of a detection's centre along and across its ray, m and rad.
  // range_radii: the range error of a one- or two-beam centre in reflector radii.
  void CentreSigmas(const Detection& d, double* sigma_range, double* sigma_bearing,
                    double range_radii = kRepeatingRangeRadii) const;

  // Covariance of T_map_lidar for the matched observations (BuildObservations'
  // noise), scaled up when the residuals are larger than the range noise.
  Eigen::Matrix3d HonestCovariance(const Pose2& T_map_lidar, double rms) const;
  // That scale on the sigmas: rms over the range noise, at least 1.
  double ResidualScale(double rms) const { return std::max(1.0, rms / options_.refinement.sigma_range); }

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
  std::array<Pose2, kMaxCandidates> candidates_{};  // T_map_vehicle of refused initialization fixes
  std::array<double, kMaxCandidates> candidate_stamps_{};
  int candidate_head_ = 0;  // where the next one goes
  int num_candidates_ = 0;
  double beam_step_ = 0.0;       // rad, |angle_increment| of the current scan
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
  std::vector<TimedMatch> window_;                       // WindowFix's matches, oldest scan first
  std::array<int, kMaxWindowScans> window_counts_{};     // matches per scan in window_
  std::array<double, kMaxWindowScans> window_stamps_{};  // s, scan ends
  int window_scans_ = 0;
  struct HeldScan {
    double stamp = 0.0;  // s, scan end
    std::vector<Detection> detections;
    std::vector<Eigen::Vector2d> points;
  };
  static constexpr int kMaxHeldScans = kMaxCandidates - 1;
  // The motion between a held scan and the next, unknown: 1-sigma per second.
  static constexpr double kHeldSpeedSigma = 1.0;     // m/s
  static constexpr double kHeldYawRateSigma = 0.3;   // rad/s
  std::array<HeldScan, kMaxHeldScans> held_{};  // ambiguous initialization scans, oldest first
  int num_held_ = 0;
  bool follow_window_ = false;  // the window of the track's first fix is still open
  std::vector<int> near_;          // map reflectors near a matched one, for AliasWithin
};

}  // namespace reflo::internal

#endif  // REFLO_SRC_CORE_LOCALIZER_IMPL_H_
