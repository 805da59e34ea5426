// SE(2) constant-velocity motion model (paper 2.4.1, eq. 18-20, done in the
// vehicle frame) with optional wheel odometry, and the per-beam de-skew of
// detections to the scan's end time. Fixed-size buffers: no allocation after
// construction.
#ifndef REFLO_CORE_MOTION_MODEL_H_
#define REFLO_CORE_MOTION_MODEL_H_

#include <array>

#include <Eigen/Core>

#include "reflo/core/localizer_options.h"
#include "reflo/core/pose2.h"
#include "reflo/core/types.h"

namespace reflo {

// Twist (vx, vy m/s in the moving frame, omega rad/s) held for dt seconds:
// the pose of the frame at t+dt in the frame at t.
Pose2 ExpSE2(const Eigen::Vector3d& twist, double dt);
// Inverse of ExpSE2 with dt = 1: the twist that moves identity to T in 1 s.
Eigen::Vector3d LogSE2(const Pose2& T);

class MotionModel {
 public:
  explicit MotionModel(const MotionOptions& options = {});

  void Reset();  // forgets the poses (odometry is kept)
  void AddPose(double stamp, const Pose2& T_map_vehicle);
  void AddOdometry(const OdomSample& sample);

  bool has_pose() const { return num_poses_ > 0; }
  // True when Twist(t) is measured (two poses, or odometry around t), not assumed zero.
  bool HasVelocity(double t) const { return num_poses_ >= 2 || OdometryCovers(t, t); }
  double last_stamp() const;
  const Pose2& last_pose() const;

  // Vehicle-frame twist at time t: odometry when a sample is near t (and the
  // source is kOdometry), else the pose-history estimate, else zero.
  Eigen::Vector3d Twist(double t) const;
  // Predicted T_map_vehicle at t (>= last_stamp), from the last pose.
  Pose2 Predict(double t) const;

 private:
  bool OdometryCovers(double t0, double t1) const;
  Eigen::Vector3d HistoryTwist() const;

  static constexpr int kMaxPoses = 16;
  static constexpr int kMaxOdom = 512;
  MotionOptions options_;
  std::array<double, kMaxPoses> pose_stamps_{};
  std::array<Pose2, kMaxPoses> poses_{};
  int pose_head_ = 0;  // index of the newest
  int num_poses_ = 0;
  std::array<OdomSample, kMaxOdom> odom_{};
  int odom_head_ = 0;
  int num_odom_ = 0;
};

// Moves a point seen at beam time t_beam into the LiDAR frame at t_end, for a
// vehicle moving with the vehicle-frame twist: translation AND rotation.
Eigen::Vector2d DeskewToEnd(const Eigen::Vector2d& p_lidar, double t_beam, double t_end,
                            const Eigen::Vector3d& twist_vehicle, const Pose2& T_vehicle_lidar);

}  // namespace reflo

#endif  // REFLO_CORE_MOTION_MODEL_H_
