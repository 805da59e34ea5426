// SE(2) motion model: the paper's constant velocity (2.4.1, eq. 18-20, done in
// the vehicle frame) extended by the forward and yaw accelerations fitted to
// the recent fixes, a velocity that decays instead of stopping after misses,
// the prediction's noise, optional wheel odometry, and the per-beam de-skew of
// detections to the scan's end time. Fixed-size buffers: no allocation after
// construction.
#ifndef REFLO_CORE_MOTION_MODEL_H_
#define REFLO_CORE_MOTION_MODEL_H_

#include <Eigen/Core>
#include <array>

#include "reflo/core/localizer_options.h"
#include "reflo/core/pose2.h"
#include "reflo/core/types.h"

namespace reflo {

// Twist (vx, vy m/s in the moving frame, omega rad/s) held for dt seconds:
// the pose of the frame at t+dt in the frame at t.
Pose2 ExpSE2(const Eigen::Vector3d& twist, double dt);
// Inverse of ExpSE2 with dt = 1: the twist that moves identity to T in 1 s.
Eigen::Vector3d LogSE2(const Pose2& T);

// 1-sigma of a prediction relative to the pose it starts from.
struct PredictionNoise {
  double sigma_xy = 0.0;     // m, per axis (isotropic)
  double sigma_theta = 0.0;  // rad
};

class MotionModel {
 public:
  explicit MotionModel(const MotionOptions& options = {});

  // Forgets the poses (odometry is kept). With carry_velocity the velocity of
  // the forgotten poses is kept, decaying as after the last fix, until two new
  // poses measure it again: a vehicle that lost its track still moves.
  void Reset(bool carry_velocity = false);
  void AddPose(double stamp, const Pose2& T_map_vehicle);
  // The twist one scan measured of itself (ScanTwistFit), carried as a
  // Reset(true)'s until two poses measure it: the first fix after a blind
  // stretch knows it without a second fix.
  void SeedTwist(double stamp, const Eigen::Vector3d& twist_vehicle);
  void AddOdometry(const OdomSample& sample);

  bool has_pose() const { return num_poses_ > 0; }
  // True when Twist(t) is measured (two poses, or odometry around t), not assumed or carried.
  bool HasVelocity(double t) const { return num_poses_ >= 2 || OdometryCovers(t, t); }
  // True when the twist was seeded by SeedTwist (a scan's own, measured by
  // the scans) and not yet replaced by two poses.
  bool HasSeededTwist() const { return seeded_ && has_carried_; }
  // True when odometry samples cover [t0, t1].
  bool OdometryCovers(double t0, double t1) const;
  double last_stamp() const;
  const Pose2& last_pose() const;
  // Fitted accelerations of the pose history (0 when not significant): m/s^2, rad/s^2.
  double accel() const { return kin_.accel; }
  double yaw_accel() const { return kin_.yaw_accel; }

  // Vehicle-frame twist at time t: odometry when a sample is near t (and the
  // source is kOdometry); else the pose history's twist carried to t with its
  // accelerations (up to accel_horizon past the last pose) and decayed after
  // coast_delay; else the carried twist of a Reset(true); else zero.
  Eigen::Vector3d Twist(double t) const;
  // The twist that de-skews a scan ending at t: as Twist, but without the
  // fitted accelerations. A fit over 0.25 s lags a ramp's end by that much, and
  // a stale acceleration bends every beam of the scan (measured: turn_2.6 mean
  // 2.65 -> 2.94 mm with it); for the gates that lag is harmless, for the
  // geometry it is not.
  Eigen::Vector3d DeskewTwist(double t) const;
  // The pose history's mean twist (no accelerations, no decay) and the time it
  // refers to (the middle of its span); false without two poses.
  bool HistoryTwistAt(Eigen::Vector3d* twist, double* t_ref) const {
    if (!kin_.valid) return false;
    *twist = kin_.twist;
    *t_ref = kin_.t_ref;
    return true;
  }
  // Predicted T_map_vehicle at t (>= last_stamp), from the last pose.
  Pose2 Predict(double t) const;
  // Uncertainty that Predict(t) adds to the last pose's.
  PredictionNoise Noise(double t) const;
  // The drift of odometry dead reckoning from the last pose to t, from the
  // distance driven and the angle turned (odom_scale_sigma,
  // odom_yaw_per_metre, odom_yaw_scale_sigma): Noise's per-second odometry
  // sigmas suit one scan, but over a blind stretch of seconds they grow with
  // time even where the vehicle stands or drives straight. Zero without
  // odometry over that interval.
  PredictionNoise OdometryDrift(double t) const;

 private:
  // The pose history's motion, fitted once per AddPose.
  struct Kinematics {
    bool valid = false;
    Eigen::Vector3d twist = Eigen::Vector3d::Zero();  // at time t_ref
    double t_ref = 0.0;
    double accel = 0.0;      // m/s^2, forward
    double yaw_accel = 0.0;  // rad/s^2
  };
  void Fit();
  Eigen::Vector3d HistoryTwist(double t, bool with_accel) const;
  double Decay(double t) const;
  // f(sample, seconds) for each piece of the piecewise-constant odometry over (t0, t].
  template <typename F>
  void ForEachOdometryPiece(double t0, double t, F&& f) const;

  static constexpr int kMaxPoses = 16;
  // 41 s at 50 Hz: dead reckoning through a blind stretch integrates from the last fix.
  static constexpr int kMaxOdom = 2048;
  MotionOptions options_;
  std::array<double, kMaxPoses> pose_stamps_{};
  std::array<Pose2, kMaxPoses> poses_{};
  int pose_head_ = 0;  // index of the newest
  int num_poses_ = 0;
  Kinematics kin_;
  bool has_carried_ = false;
  bool seeded_ = false;  // the carried twist came from SeedTwist
  Eigen::Vector3d carried_twist_ = Eigen::Vector3d::Zero();  // at carried_stamp_
  double carried_stamp_ = 0.0;
  std::array<OdomSample, kMaxOdom> odom_{};
  int odom_head_ = 0;
  int num_odom_ = 0;
};

// Moves a point seen at beam time t_beam into the LiDAR frame at t_end, for a
// vehicle moving with the vehicle-frame twist: translation AND rotation.
// d_yaw_rate (may be null): the result's derivative by the twist's yaw rate.
Eigen::Vector2d DeskewToEnd(const Eigen::Vector2d& p_lidar, double t_beam, double t_end,
                            const Eigen::Vector3d& twist_vehicle, const Pose2& T_vehicle_lidar,
                            Eigen::Vector2d* d_yaw_rate = nullptr);

}  // namespace reflo

#endif  // REFLO_CORE_MOTION_MODEL_H_
