#include "reflo/core/motion_model.h"

#include <cmath>

namespace reflo {
namespace {

// sin(t)/t and (1-cos(t))/t with their series near 0.
void SeriesSC(double t, double* a, double* b) {
  if (std::abs(t) < 1e-6) {
    *a = 1.0 - t * t / 6.0;
    *b = t / 2.0;
  } else {
    *a = std::sin(t) / t;
    *b = (1.0 - std::cos(t)) / t;
  }
}

}  // namespace

Pose2 ExpSE2(const Eigen::Vector3d& twist, double dt) {
  const double th = twist.z() * dt;
  const double ux = twist.x() * dt, uy = twist.y() * dt;
  double a, b;
  SeriesSC(th, &a, &b);
  return Pose2(a * ux - b * uy, b * ux + a * uy, th);
}

Eigen::Vector3d LogSE2(const Pose2& T) {
  const double th = T.theta;
  double a, b;
  SeriesSC(th, &a, &b);
  // Inverse of [[a,-b],[b,a]].
  const double det = a * a + b * b;
  const double ux = (a * T.x + b * T.y) / det;
  const double uy = (-b * T.x + a * T.y) / det;
  return {ux, uy, th};
}

MotionModel::MotionModel(const MotionOptions& options) : options_(options) {}

void MotionModel::Reset() {
  num_poses_ = 0;
  pose_head_ = 0;
}

double MotionModel::last_stamp() const { return num_poses_ ? pose_stamps_[pose_head_] : 0.0; }
const Pose2& MotionModel::last_pose() const { return poses_[pose_head_]; }

void MotionModel::AddPose(double stamp, const Pose2& T) {
  if (num_poses_ > 0 && !(stamp > pose_stamps_[pose_head_])) {
    // Same or older stamp: replace the newest rather than divide by a zero interval.
    poses_[pose_head_] = T;
    pose_stamps_[pose_head_] = stamp;
    return;
  }
  if (num_poses_ > 0 && stamp - pose_stamps_[pose_head_] > options_.max_history_gap) Reset();
  pose_head_ = (pose_head_ + 1) % kMaxPoses;
  poses_[pose_head_] = T;
  pose_stamps_[pose_head_] = stamp;
  if (num_poses_ < kMaxPoses) ++num_poses_;
}

void MotionModel::AddOdometry(const OdomSample& s) {
  if (!std::isfinite(s.stamp) || !std::isfinite(s.v) || !std::isfinite(s.omega)) return;
  if (num_odom_ > 0 && s.stamp < odom_[odom_head_].stamp) return;  // out of order: dropped
  odom_head_ = (odom_head_ + 1) % kMaxOdom;
  odom_[odom_head_] = s;
  if (num_odom_ < kMaxOdom) ++num_odom_;
}

Eigen::Vector3d MotionModel::HistoryTwist() const {
  const int n = std::min(num_poses_, std::max(2, options_.history));
  if (n < 2) return Eigen::Vector3d::Zero();
  const int oldest = (pose_head_ - (n - 1) + kMaxPoses) % kMaxPoses;
  const double dt = pose_stamps_[pose_head_] - pose_stamps_[oldest];
  if (!(dt > 0.0)) return Eigen::Vector3d::Zero();
  return LogSE2(poses_[oldest].inverse() * poses_[pose_head_]) / dt;
}

bool MotionModel::OdometryCovers(double t0, double t1) const {
  if (options_.prediction != PredictionSource::kOdometry || num_odom_ == 0) return false;
  const int oldest = (odom_head_ - (num_odom_ - 1) + kMaxOdom) % kMaxOdom;
  // Samples every <= 0.1 s around the interval: a stale odometry stream is not trusted.
  return odom_[oldest].stamp <= t0 + 0.1 && odom_[odom_head_].stamp >= t1 - 0.1;
}

Eigen::Vector3d MotionModel::Twist(double t) const {
  if (OdometryCovers(t, t)) {
    // The newest sample at or before t (or the oldest if all are after t).
    for (int k = 0; k < num_odom_; ++k) {
      const OdomSample& s = odom_[(odom_head_ - k + kMaxOdom) % kMaxOdom];
      if (s.stamp <= t || k == num_odom_ - 1) return {s.v, 0.0, s.omega};
    }
  }
  return HistoryTwist();
}

Pose2 MotionModel::Predict(double t) const {
  if (num_poses_ == 0) return Pose2();
  const double t0 = pose_stamps_[pose_head_];
  const Pose2& T0 = poses_[pose_head_];
  if (!(t > t0)) return T0;
  if (OdometryCovers(t0, t)) {
    // Piecewise-constant integration of the samples over (t0, t].
    int first = 0;  // walk back to the newest sample at or before t0
    while (first < num_odom_ - 1 && odom_[(odom_head_ - first + kMaxOdom) % kMaxOdom].stamp > t0) ++first;
    Pose2 T = T0;
    double tc = t0;
    for (int k = first; k >= 0 && tc < t; --k) {
      const OdomSample& s = odom_[(odom_head_ - k + kMaxOdom) % kMaxOdom];
      const double t_next =
          k > 0 ? std::min(t, odom_[(odom_head_ - k + 1 + kMaxOdom) % kMaxOdom].stamp) : t;
      if (t_next > tc) {
        T = T * ExpSE2({s.v, 0.0, s.omega}, t_next - tc);
        tc = t_next;
      }
    }
    return T;
  }
  return T0 * ExpSE2(HistoryTwist(), t - t0);
}

Eigen::Vector2d DeskewToEnd(const Eigen::Vector2d& p_lidar, double t_beam, double t_end,
                            const Eigen::Vector3d& twist, const Pose2& T_vehicle_lidar) {
  // T_end_beam: the vehicle at beam time expressed in the vehicle frame at t_end.
  const Pose2 T_end_beam = ExpSE2(twist, t_beam - t_end);
  return T_vehicle_lidar.inverse() * (T_end_beam * (T_vehicle_lidar * p_lidar));
}

}  // namespace reflo
