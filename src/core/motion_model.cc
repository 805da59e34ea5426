#include "reflo/core/motion_model.h"

#include <algorithm>
#include <cmath>
#include <limits>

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

void MotionModel::Reset(bool carry_velocity) {
  if (carry_velocity && num_poses_ >= 2 && kin_.valid) {
    carried_twist_ = HistoryTwist(pose_stamps_[pose_head_], /*with_accel=*/true);
    carried_stamp_ = pose_stamps_[pose_head_];
    has_carried_ = true;
  } else if (!carry_velocity) {
    has_carried_ = false;
  }
  seeded_ = false;
  num_poses_ = 0;
  pose_head_ = 0;
  kin_ = Kinematics();
}

void MotionModel::SeedTwist(double stamp, const Eigen::Vector3d& twist_vehicle) {
  if (!std::isfinite(stamp) || !twist_vehicle.allFinite() || num_poses_ >= 2) return;
  carried_twist_ = twist_vehicle;
  carried_stamp_ = stamp;
  has_carried_ = true;
  seeded_ = true;
}

double MotionModel::last_stamp() const { return num_poses_ ? pose_stamps_[pose_head_] : 0.0; }
const Pose2& MotionModel::last_pose() const { return poses_[pose_head_]; }

void MotionModel::AddPose(double stamp, const Pose2& T) {
  if (num_poses_ > 0 && !(stamp > pose_stamps_[pose_head_])) {
    // Same or older stamp: replace the newest rather than divide by a zero interval.
    poses_[pose_head_] = T;
    pose_stamps_[pose_head_] = stamp;
    Fit();
    return;
  }
  if (num_poses_ > 0 && stamp - pose_stamps_[pose_head_] > options_.max_history_gap)
    Reset(/*carry_velocity=*/true);
  pose_head_ = (pose_head_ + 1) % kMaxPoses;
  poses_[pose_head_] = T;
  pose_stamps_[pose_head_] = stamp;
  if (num_poses_ < kMaxPoses) ++num_poses_;
  if (num_poses_ >= 2) has_carried_ = false;  // measured again
  Fit();
}

void MotionModel::AddOdometry(const OdomSample& s) {
  if (!std::isfinite(s.stamp) || !std::isfinite(s.v) || !std::isfinite(s.omega)) return;
  if (num_odom_ > 0 && s.stamp < odom_[odom_head_].stamp) return;  // out of order: dropped
  odom_head_ = (odom_head_ + 1) % kMaxOdom;
  odom_[odom_head_] = s;
  if (num_odom_ < kMaxOdom) ++num_odom_;
}

namespace {

// Least-squares line y = a + b (t - t_mean) through (t_k, y_k); se: the
// standard error of b (infinite with fewer than 3 points).
void FitLine(const double* t, const double* y, int n, double* slope, double* se) {
  double tm = 0.0, ym = 0.0;
  for (int k = 0; k < n; ++k) {
    tm += t[k];
    ym += y[k];
  }
  tm /= n;
  ym /= n;
  double stt = 0.0, sty = 0.0;
  for (int k = 0; k < n; ++k) {
    stt += (t[k] - tm) * (t[k] - tm);
    sty += (t[k] - tm) * (y[k] - ym);
  }
  *slope = stt > 0.0 ? sty / stt : 0.0;
  *se = std::numeric_limits<double>::infinity();
  if (n < 3 || !(stt > 0.0)) return;
  double ss = 0.0;
  for (int k = 0; k < n; ++k) {
    const double r = y[k] - ym - *slope * (t[k] - tm);
    ss += r * r;
  }
  *se = std::sqrt(ss / (n - 2) / stt);
}

}  // namespace

void MotionModel::Fit() {
  kin_ = Kinematics();
  // The paper's twist: the mean over the last `history` poses, at the middle of that span.
  const int n = std::min(num_poses_, std::max(2, options_.history));
  if (n < 2) return;
  const int oldest = (pose_head_ - (n - 1) + kMaxPoses) % kMaxPoses;
  const double span = pose_stamps_[pose_head_] - pose_stamps_[oldest];
  if (!(span > 0.0)) return;
  kin_.valid = true;
  kin_.twist = LogSE2(poses_[oldest].inverse() * poses_[pose_head_]) / span;
  kin_.t_ref = 0.5 * (pose_stamps_[oldest] + pose_stamps_[pose_head_]);
  // Accelerations: a line through the per-interval twists of the last accel_history poses.
  const int na = std::min(num_poses_, options_.accel_history);
  if (na < 4) return;
  std::array<double, kMaxPoses> t{}, v{}, w{};
  int m = 0;
  for (int k = na - 1; k >= 1; --k) {
    const int a = (pose_head_ - k + kMaxPoses) % kMaxPoses;
    const int b = (a + 1) % kMaxPoses;
    const double dt = pose_stamps_[b] - pose_stamps_[a];
    if (!(dt > 0.0)) continue;
    const Eigen::Vector3d xi = LogSE2(poses_[a].inverse() * poses_[b]) / dt;
    t[m] = 0.5 * (pose_stamps_[a] + pose_stamps_[b]);
    v[m] = xi.x();
    w[m] = xi.z();
    ++m;
  }
  if (m < 3) return;
  double slope = 0.0, se = 0.0;
  FitLine(t.data(), w.data(), m, &slope, &se);
  if (std::abs(slope) > std::max(options_.min_yaw_accel, options_.accel_significance * se))
    kin_.yaw_accel = slope;
  FitLine(t.data(), v.data(), m, &slope, &se);
  if (std::abs(slope) > std::max(options_.min_accel, options_.accel_significance * se)) kin_.accel = slope;
}

double MotionModel::Decay(double t) const {
  const double t_fix = num_poses_ >= 2 || !has_carried_ ? pose_stamps_[pose_head_] : carried_stamp_;
  const double coast = t - t_fix - options_.coast_delay;
  return coast > 0.0 ? std::exp(-coast / options_.coast_time_constant) : 1.0;
}

Eigen::Vector3d MotionModel::HistoryTwist(double t, bool with_accel) const {
  if (kin_.valid) {
    const double tau =
        with_accel ? std::min(t, pose_stamps_[pose_head_] + options_.accel_horizon) - kin_.t_ref : 0.0;
    const Eigen::Vector3d tw = kin_.twist + Eigen::Vector3d(kin_.accel * tau, 0.0, kin_.yaw_accel * tau);
    return tw * Decay(t);
  }
  if (has_carried_) return carried_twist_ * Decay(t);
  return Eigen::Vector3d::Zero();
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
  return HistoryTwist(t, /*with_accel=*/true);
}

Eigen::Vector3d MotionModel::DeskewTwist(double t) const {
  return OdometryCovers(t, t) ? Twist(t) : HistoryTwist(t, /*with_accel=*/false);
}

Pose2 MotionModel::Predict(double t) const {
  if (num_poses_ == 0) return Pose2();
  const double t0 = pose_stamps_[pose_head_];
  const Pose2& T0 = poses_[pose_head_];
  if (!(t > t0)) return T0;
  if (OdometryCovers(t0, t)) {
    Pose2 T = T0;
    ForEachOdometryPiece(t0, t, [&T](const OdomSample& s, double h) { T = T * ExpSE2({s.v, 0.0, s.omega}, h); });
    return T;
  }
  const bool varying = kin_.accel != 0.0 || kin_.yaw_accel != 0.0 || Decay(t) < 1.0;
  if (!varying) return T0 * ExpSE2(HistoryTwist(t, true), t - t0);
  // A twist that changes along the interval: midpoint steps of at most 10 ms.
  const int steps = std::clamp(static_cast<int>(std::ceil((t - t0) / 0.01)), 1, 64);
  const double h = (t - t0) / steps;
  Pose2 T = T0;
  for (int k = 0; k < steps; ++k) T = T * ExpSE2(HistoryTwist(t0 + (k + 0.5) * h, true), h);
  return T;
}

template <typename F>
void MotionModel::ForEachOdometryPiece(double t0, double t, F&& f) const {
  // Piecewise-constant samples over (t0, t]: walk back to the newest sample at or before t0.
  int first = 0;
  while (first < num_odom_ - 1 && odom_[(odom_head_ - first + kMaxOdom) % kMaxOdom].stamp > t0) ++first;
  double tc = t0;
  for (int k = first; k >= 0 && tc < t; --k) {
    const OdomSample& s = odom_[(odom_head_ - k + kMaxOdom) % kMaxOdom];
    const double t_next = k > 0 ? std::min(t, odom_[(odom_head_ - k + 1 + kMaxOdom) % kMaxOdom].stamp) : t;
    if (t_next > tc) {
      f(s, t_next - tc);
      tc = t_next;
    }
  }
}

PredictionNoise MotionModel::OdometryDrift(double t) const {
  PredictionNoise n;
  if (num_poses_ == 0) return n;
  const double t0 = pose_stamps_[pose_head_];
  if (!(t > t0) || !OdometryCovers(t0, t)) return n;
  double distance = 0.0, turned = 0.0;
  ForEachOdometryPiece(t0, t, [&](const OdomSample& s, double h) {
    distance += std::abs(s.v) * h;
    turned += std::abs(s.omega) * h;
  });
  n.sigma_theta = options_.odom_yaw_per_metre * distance + options_.odom_yaw_scale_sigma * turned;
  // A heading error that grows along the path displaces the end by half of it times the distance.
  n.sigma_xy = options_.odom_scale_sigma * distance + 0.5 * distance * n.sigma_theta;
  return n;
}

PredictionNoise MotionModel::Noise(double t) const {
  PredictionNoise n;
  if (num_poses_ == 0) return n;
  const double t0 = pose_stamps_[pose_head_];
  const double dt = std::max(0.0, t - t0);
  const double speed = std::abs(Twist(t).x());
  if (OdometryCovers(t0, t)) {
    n.sigma_theta = options_.sigma_odom_yaw_rate * dt;
    n.sigma_xy = options_.sigma_odom_velocity * dt + speed * dt * n.sigma_theta;
    return n;
  }
  const double yaw_accel = options_.sigma_yaw_accel + options_.accel_uncertainty * std::abs(kin_.yaw_accel);
  const double accel = options_.sigma_accel + options_.accel_uncertainty * std::abs(kin_.accel);
  // Without a measured velocity the vehicle may move at any speed it can reach.
  const double sigma_v = HasVelocity(t) ? options_.sigma_velocity
                         : has_carried_
                             ? options_.sigma_velocity + std::abs(carried_twist_.x()) * (1.0 - Decay(t))
                             : options_.max_speed / 3.0;
  n.sigma_theta = options_.sigma_yaw_rate * dt + 0.5 * yaw_accel * dt * dt;
  n.sigma_xy = sigma_v * dt + 0.5 * accel * dt * dt + speed * dt * n.sigma_theta;
  return n;
}

Eigen::Vector2d DeskewToEnd(const Eigen::Vector2d& p_lidar, double t_beam, double t_end,
                            const Eigen::Vector3d& twist, const Pose2& T_vehicle_lidar,
                            Eigen::Vector2d* d_yaw_rate) {
  // T_vehicle_lidar^-1 * T_end_beam * T_vehicle_lidar * p, with T_end_beam =
  // ExpSE2(twist, t_beam - t_end) the vehicle at beam time in the vehicle
  // frame at t_end. Written out: it runs for every match in every step of the
  // scan-twist fits, where composing Pose2s took five sincos instead of two.
  const double dt = t_beam - t_end;
  const double th = twist.z() * dt;
  const double s = std::sin(th), c = std::cos(th);
  double a, b;
  if (std::abs(th) < 1e-6) {
    a = 1.0 - th * th / 6.0;
    b = th / 2.0;
  } else {
    a = s / th;
    b = (1.0 - c) / th;
  }
  const double ux = twist.x() * dt, uy = twist.y() * dt;
  const double cm = std::cos(T_vehicle_lidar.theta), sm = std::sin(T_vehicle_lidar.theta);
  const double vx = cm * p_lidar.x() - sm * p_lidar.y() + T_vehicle_lidar.x;
  const double vy = sm * p_lidar.x() + cm * p_lidar.y() + T_vehicle_lidar.y;
  const double ex = c * vx - s * vy + (a * ux - b * uy) - T_vehicle_lidar.x;
  const double ey = s * vx + c * vy + (b * ux + a * uy) - T_vehicle_lidar.y;
  if (d_yaw_rate != nullptr) {
    // d/d(yaw rate) = dt * d/d(th); a' and b' are those of a and b above.
    double da, db;
    if (std::abs(th) < 1e-6) {
      da = -th / 3.0;
      db = 0.5 - th * th / 8.0;
    } else {
      da = (c * th - s) / (th * th);
      db = (s * th - (1.0 - c)) / (th * th);
    }
    const double dex = (-s * vx - c * vy + (da * ux - db * uy)) * dt;
    const double dey = (c * vx - s * vy + (db * ux + da * uy)) * dt;
    *d_yaw_rate = Eigen::Vector2d(cm * dex + sm * dey, -sm * dex + cm * dey);
  }
  return {cm * ex + sm * ey, -sm * ex + cm * ey};
}

}  // namespace reflo
