// The yaw rate a scan's own matched reflectors imply. A scan is taken over a
// whole revolution, so reflectors seen early and late are de-skewed by
// different rotations: a yaw-rate error of 0.1 rad/s moves a reflector at 10 m
// seen 25 ms before the scan end by 25 mm against one seen at the end, far
// above the centre noise. Solving for the pose and the yaw rate together needs
// no earlier fix, so unlike a yaw rate measured between two fixes it does not
// feed one fix's heading error into the next. No allocation.
#ifndef REFLO_CORE_SCAN_TWIST_H_
#define REFLO_CORE_SCAN_TWIST_H_

#include <Eigen/Core>

#include "reflo/core/pose2.h"

namespace reflo {

// A detection as measured (LiDAR frame at its own beam time) and the map reflector it matched.
struct TimedMatch {
  Eigen::Vector2d p_lidar = Eigen::Vector2d::Zero();  // m
  double time = 0.0;                                  // s, beam time
  Eigen::Vector2d p_map = Eigen::Vector2d::Zero();    // m
  double sigma_range = 0.005;                         // m, 1-sigma of the centre's range
  double sigma_bearing = 0.001;                       // rad, 1-sigma of the centre's bearing
};

struct ScanTwistResult {
  Pose2 T_map_lidar;            // at t_end
  double yaw_rate = 0.0;        // rad/s, vehicle
  double sigma_yaw_rate = 0.0;  // rad/s, 1-sigma from the matches' sigmas
  double yaw_accel = 0.0;       // rad/s^2, within the scan
  double chi2 = 0.0;            // sum of the squared whitened residuals of the matches (no prior)
};

// Gauss-Newton over (x, y, theta of T_map_lidar at t_end, yaw rate at t_ref,
// yaw acceleration) on the point residuals T_map_lidar * deskew(p_lidar) -
// p_map, split into range and bearing and whitened by each match's sigmas (a
// far reflector hit by one beam has its bearing quantised to the beam: left
// at a uniform 5 mm it decides the yaw rate, 0.1-0.25 rad/s off), where each detection is de-skewed with the yaw rate at the middle of
// its interval to t_end (yaw rate + yaw accel * (that time - t_ref)); the yaw
// acceleration has a weak prior about yaw_accel; the forward and lateral speed
// stay as in twist_guess. Needs 3 matches; false when the yaw rate is not
// observable (detections at one instant) or a step fails.
bool EstimateScanYawRate(const TimedMatch* matches, int count, double t_end, double t_ref, double yaw_accel,
                         const Eigen::Vector3d& twist_guess, const Pose2& T_map_lidar_guess,
                         const Pose2& T_vehicle_lidar, ScanTwistResult* result);

// The whitened residual of one match at q = (x, y, theta, yaw rate, yaw
// acceleration) and its Jacobian (may be null); exposed for the numeric test.
void ScanTwistResidual(const TimedMatch& m, const double* q, double t_end, double t_ref,
                       const Eigen::Vector3d& twist, const Pose2& T_vehicle_lidar, Eigen::Vector2d* residual,
                       Eigen::Matrix<double, 2, 5>* jacobian);

// What a scan's own matches say of its pose and its whole twist.
struct ScanTwistFit {
  Pose2 T_map_lidar;                                   // at t_end
  Eigen::Vector3d twist = Eigen::Vector3d::Zero();     // vx, vy (m/s, vehicle frame), omega (rad/s)
  Eigen::Matrix3d twist_cov = Eigen::Matrix3d::Zero();  // of twist
  Eigen::Matrix3d pose_cov = Eigen::Matrix3d::Zero();   // of (x, y, theta) of T_map_lidar, twist free
  double rms = 0.0;                                    // m, of the point residuals after the fit
  double chi2 = 0.0;                                   // sum of the squared whitened residuals (no prior)
  double max_whitened = 0.0;                           // the largest whitened residual's norm (sigmas)
};

// A vehicle that re-acquires its track knows no velocity, yet it moves: at
// 2 m/s it travels 0.1 m in one revolution, and reflectors on both sides of
// the scan's seam (beam 0 behind the vehicle, where a reversing vehicle
// sees the area it backs into) are then 0.1 m inconsistent. Gauss-Newton
// over (x, y, theta of T_map_lidar at t_end, vx, vy, omega held over the
// scan) on the whitened point residuals, as EstimateScanYawRate; the twist
// has a prior about twist_prior with per-component prior_sigma (keeps it
// bounded where the matches bunch in time: read twist_cov to see how much the
// scan itself said). Needs 3 matches; false when a step fails.
bool EstimateScanTwist(const TimedMatch* matches, int count, double t_end, const Eigen::Vector3d& twist_prior,
                       const Eigen::Vector3d& prior_sigma, const Pose2& T_map_lidar_guess,
                       const Pose2& T_vehicle_lidar, ScanTwistFit* fit);

// The whitened residual of one match at q = (x, y, theta, vx, vy, omega) and
// its Jacobian (may be null); exposed for the numeric test.
void ScanTwistFullResidual(const TimedMatch& m, const double* q, double t_end, const Pose2& T_vehicle_lidar,
                           Eigen::Vector2d* residual, Eigen::Matrix<double, 2, 6>* jacobian);

}  // namespace reflo

#endif  // REFLO_CORE_SCAN_TWIST_H_
