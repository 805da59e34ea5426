// Every threshold of the localizer, in SI units, with the paper's defaults
// (sorla-files.md section 3, reference-implementation-notes.md section 3)
// converted where the paper gives one, and measured values where reflo goes
// past the paper. LoadLocalizerConfig (reflo/config) overrides them from YAML
// with keys mirroring these structs.
#ifndef REFLO_CORE_LOCALIZER_OPTIONS_H_
#define REFLO_CORE_LOCALIZER_OPTIONS_H_

#include <string>

#include "reflo/common/status.h"
#include "reflo/core/pose_solver.h"
#include "reflo/core/reflector_extractor.h"

namespace reflo {

// Initialization (paper 2.3) and global initialization against the whole map.
struct InitOptions {
  // Pair-distance gate z_f, m (paper: 400 mm; reflo's centres are far better
  // than the paper's, so a tighter gate cuts the hypotheses by ~10x).
  double pair_distance_tolerance = 0.05;
  // Triangle-angle gate g_f, rad (paper: 6 deg).
  double angle_tolerance = 0.1047;
  // Only triangle angles inside [min_angle, max_angle] are trusted, rad (paper: 5..175 deg).
  double min_angle = 0.0873;
  double max_angle = 3.0543;
  // At least this many detections must be explained by a hypothesis (paper: 3).
  int min_reflectors = 3;
  // Up to this many detections (nearest first) form base pairs.
  int max_base_detections = 8;
  // A detection is explained by a hypothesis when its map point is within this, m.
  double verify_gate = 0.15;
  // Map reflectors farther than this from the LiDAR are not expected to be seen, m.
  double visible_range = 15.0;
  // Score penalty per expected-visible map reflector that was not detected
  // (an explained detection scores 1).
  double missing_penalty = 0.25;
  // Refuse to lock when the second-best distinct hypothesis scores within this of the best.
  double ambiguity_margin = 1.0;
  // Two hypotheses are distinct when they differ by more than this, m / rad.
  double distinct_translation = 0.3;
  double distinct_rotation = 0.1;
  // Map pairs longer than this are not indexed, m.
  double max_pair_distance = 30.0;
  // While the velocity is unknown (fewer than two poses, no odometry) a fix
  // with a larger RMS is tentative: it seeds the track but is reported as not
  // localized, since a moving vehicle's scan cannot be de-skewed yet (a first
  // fix at 1.5 m/s was 0.1 m off with rms 33 mm: recovery scenario), m.
  double max_tentative_rms = 0.02;
  // ... and likewise one whose position 1-sigma exceeds this, m: far reflectors
  // in a narrow cone hide the error of the missing de-skew from the rms.
  double max_tentative_sigma = 0.025;

  Status Validate() const;
};

enum class AssociationMethod {
  kGatedNearestNeighbour,  // sigma-gated, then optimal one-to-one assignment
  kPaperWeight,            // w = |dd|*|da| of eq. 23-25, greedy as in the paper
};

// Navigation matching (paper 2.4.2).
struct MatchOptions {
  AssociationMethod method = AssociationMethod::kGatedNearestNeighbour;
  // Detections and map reflectors are used inside (d_near, d_far), m (paper: 0.4 / 30 m).
  double d_near = 0.4;
  double d_far = 30.0;
  // 1-sigma of the predicted position / heading per scan of prediction, m / rad.
  double prediction_sigma_xy = 0.03;
  double prediction_sigma_theta = 0.005;
  // 1-sigma range noise of a detection, m.
  double range_sigma = 0.01;
  // Gate in sigma units (chi with 2 dof: 3.5 sigma keeps ~99.8 %).
  double gate_sigma = 3.5;
  // Absolute gate cap, m (paper: matching_dist_thres 400 mm).
  double max_gate = 0.4;
  // Paper weight mode: gates on range and bearing and on the product w.
  double paper_range_gate = 0.4;      // m (400 mm)
  double paper_bearing_gate = 0.1047; // rad (6 deg)
  double paper_weight_gate = 0.0419;  // m*rad (2400 mm*deg)
  // Fewer matched reflectors than this is a mismatch (paper num_ref_nav: 3).
  int min_matched = 3;
  // Association + solve rounds per scan (the second re-associates at the solved pose).
  int iterations = 2;
  // After the solve, a match whose residual exceeds this is dropped and the
  // pose solved again, up to max_outliers times (a partly occluded reflector
  // at a wall edge gives a centre ~0.1 m off: measured in the recovery scenario), m.
  double outlier_residual = 0.06;
  int max_outliers = 2;
  // Grid cell size of the map index, m.
  double grid_cell = 2.0;

  Status Validate() const;
};

enum class PredictionSource {
  kPoseHistory,  // SE(2) constant velocity from the recent poses (eq. 18-20)
  kOdometry,     // wheel odometry when samples cover the interval, else history
};

enum class DeskewMode {
  kOff,        // detections as measured (the paper without eq. 21)
  kPerBeam,    // every detection moved to the scan end by its own beam time
};

struct MotionOptions {
  PredictionSource prediction = PredictionSource::kOdometry;
  DeskewMode deskew = DeskewMode::kPerBeam;
  // Poses used for the velocity estimate (paper N; the reference uses 5).
  int history = 3;
  // Longer gaps than this between poses reset the velocity to zero, s.
  double max_history_gap = 0.5;
  // Largest speed / yaw rate the vehicle can reach; a jump beyond is rejected.
  double max_speed = 6.0;      // m/s
  double max_yaw_rate = 3.0;   // rad/s
  // Slack on the jump test, m / rad (absorbs noise at standstill).
  double jump_slack_translation = 0.15;
  double jump_slack_rotation = 0.05;

  // Accelerations. The recent fixes give per-interval twists; a line through
  // them gives the forward and yaw accelerations, which the prediction carries
  // when they stand out of the noise (a corner entered with the yaw rate rising
  // 0 -> 1.4 rad/s in 0.3 s is 4.7 rad/s^2: a constant-velocity prediction is
  // then 0.35 deg off after one scan and the error compounds on a miss).
  int accel_history = 6;              // poses in the fit (>= 4 gives 3 intervals)
  double min_yaw_accel = 0.5;         // rad/s^2: smaller fitted values are taken as 0
  double min_accel = 0.3;             // m/s^2: likewise for the forward acceleration
  double accel_significance = 3.0;    // a fitted acceleration is used when |value| > this * its standard error
  // s after the last fix: the accelerations are extrapolated no further (a ramp
  // ends without warning; 0.3 s of a stale 4.7 rad/s^2 is 12 deg after misses: turn_ramps)
  double accel_horizon = 0.1;
  // After the last fix the velocity is held for coast_delay, then decays with
  // coast_time_constant: a vehicle that drives on through a blind stretch is
  // not stopped in the model, one that stopped is not predicted to run away.
  double coast_delay = 0.5;           // s
  double coast_time_constant = 2.0;   // s

  // Prediction noise (1-sigma) added to the last fix's covariance, without odometry:
  double sigma_velocity = 0.05;       // m/s, error of the fitted forward speed
  double sigma_yaw_rate = 0.02;       // rad/s, error of the fitted yaw rate
  double sigma_accel = 1.0;           // m/s^2, unmodelled forward acceleration
  double sigma_yaw_accel = 1.0;       // rad/s^2, unmodelled yaw acceleration
  double accel_uncertainty = 0.5;     // fraction of the measured |acceleration| added to the two above
  // ... and with odometry (its speed and yaw-rate errors, scale error included):
  double sigma_odom_velocity = 0.03;  // m/s
  double sigma_odom_yaw_rate = 0.01;  // rad/s
  // ... and over a blind stretch, dead reckoning's drift (MotionModel::OdometryDrift), 1-sigma:
  double odom_scale_sigma = 0.02;     // fraction of the distance driven (the simulator's scale error is 0.01)
  double odom_yaw_per_metre = 0.002;  // rad per metre driven (0.11 deg/m)
  double odom_yaw_scale_sigma = 0.02; // fraction of the angle turned

  Status Validate() const;
};

// What the tracker does when the gated association alone cannot make a fix.
struct TrackingOptions {
  // Relocalization: when the gated association fails with at least
  // init.min_reflectors detections, the detections are matched in the same scan
  // against the map reflectors near the predicted position, heading free (pair
  // lengths and triangle angles, verified and refused when ambiguous, as in
  // initialization).
  bool relocalize = true;
  double reloc_radius = 1.5;          // m around the predicted LiDAR position
  double reloc_radius_growth = 1.0;   // m per second since the last fix
  double reloc_max_radius = 5.0;      // m
  // Lost with odometry over the whole time since the last fix: the
  // dead-reckoned pose is tracked from (gates from its covariance, the
  // relocalization region 3 sigma) while its position 1-sigma (sqrt of the
  // trace, LiDAR frame) is at most this; beyond it, and without odometry,
  // only initialization on the whole map. 0 turns it off. m.
  double dead_reckoning_max_sigma = 1.0;
  // Lost or not yet localized, without a fix: the matches of up to this many
  // consecutive refused initialization scans are solved together for the pose
  // and one twist (at least 3 scans over 0.095 s; reported under
  // status.max_position_sigma). 0 turns it off; at most 8.
  int window_scans = 6;
  // Weak scans: 2+ matches whose geometry alone does not pass the position
  // sigma gate are fused with the prediction (its covariance as a prior) when
  // the prediction is good; the fused covariance decides status 3 or 4.
  bool fuse_weak = true;
  int fuse_min_matched = 2;
  double fuse_max_prior_sigma = 0.15;  // m: a prediction less certain than this is no prior
  // A fused pose is reported (status 3) when its position 1-sigma is at most
  // this: tighter than status.max_position_sigma, because the biases of partly
  // hidden far reflectors repeat from scan to scan and the filter cannot see
  // them (recovery scenario: 2-reflector fusions at 17 m were up to 92 mm off
  // under the 50 mm gate), m.
  double fuse_max_position_sigma = 0.025;
  // ... and its heading 1-sigma at most this: two reflectors fix the position
  // but leave the heading to the prior, which after misses in a corner can be
  // degrees off (turn_ramps without odometry: 3.5 deg under the position gate), rad.
  double fuse_max_heading_sigma = 0.0035;
  // The fused pose must agree with the prediction (Mahalanobis^2, 3 dof; 16.3 is 99.9 %)
  // and every observation with the fused pose (whitened residual norm, sigma).
  double fuse_max_innovation = 16.3;
  double fuse_max_residual = 4.0;

  Status Validate() const;
};

// Status codes of interfaces.md section 6.
struct StatusOptions {
  double excellent_rms = 0.010;  // m: status 1 at or below
  double good_rms = 0.100;       // m: status 2 at or below
  double normal_rms = 0.500;     // m: status 3 at or below; above: mismatch (4)
  // Consecutive mismatches after which the track is lost (status 5).
  int max_consecutive_failures = 10;
  // A fix whose position 1-sigma (Gauss-Newton covariance, inflated by
  // rms / refinement.sigma_range when the residuals are larger than the model)
  // exceeds this is not trusted: few, far reflectors in a narrow cone can have
  // a small RMS and a pose 0.2 m off (measured in the recovery scenario), m.
  double max_position_sigma = 0.05;

  Status Validate() const;
};

enum class SolveMethod {
  kSvd,              // eq. 26-33 only
  kSvdGaussNewton,   // SVD, then range/bearing Gauss-Newton with covariance
};

// The range/bearing noise of the Gauss-Newton step is GaussNewtonOptions'
// sigma_range / sigma_bearing (LocalizerOptions::refinement).
struct SolveOptions {
  SolveMethod method = SolveMethod::kSvdGaussNewton;

  Status Validate() const;
};

struct LocalizerOptions {
  ExtractorOptions extraction;
  InitOptions init;
  MotionOptions motion;
  MatchOptions matching;
  SolveOptions solve;
  GaussNewtonOptions refinement;
  StatusOptions status;
  TrackingOptions tracking;

  // Checks every field; the message names the offending field.
  Status Validate() const;
};

const char* ToString(AssociationMethod m);
const char* ToString(PredictionSource p);
const char* ToString(DeskewMode d);
const char* ToString(SolveMethod s);

}  // namespace reflo

#endif  // REFLO_CORE_LOCALIZER_OPTIONS_H_
