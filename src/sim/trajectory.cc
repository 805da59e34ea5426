#include "reflo/sim/trajectory.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <string>

namespace reflo::sim {
namespace {

using Complex = std::complex<double>;

// Integral over [0, tau] of (v0 + a s) * exp(i * omega * s) ds, exact.
// For small |omega * tau| the closed form cancels badly, so a power series is
// used there (truncation error below 1e-17 relative for |omega tau| < 0.05).
Complex IntegrateConstantOmega(double v0, double a, double omega, double tau) {
  if (omega == 0.0) return v0 * tau + 0.5 * a * tau * tau;  // straight (most of the time)
  const double wt = omega * tau;
  if (std::abs(wt) < 0.05) {
    Complex sum = 0.0, term = 1.0;  // term = (i omega)^n / n!
    double tau_pow = tau;           // tau^(n+1)
    for (int n = 0; n <= 10; ++n) {
      sum += term * (v0 * tau_pow / (n + 1) + a * tau_pow * tau / (n + 2));
      term *= Complex(0.0, omega) / static_cast<double>(n + 1);
      tau_pow *= tau;
    }
    return sum;
  }
  const Complex iw(0.0, omega);
  const Complex e = std::exp(Complex(0.0, wt));
  return ((v0 + a * tau) * e - v0) / iw + a * (e - 1.0) / (omega * omega);
}

// Same with a linearly varying yaw rate: composite 5-point Gauss-Legendre on
// pieces of at most 20 ms (the integrand is analytic and slowly varying).
Complex IntegrateRampOmega(double v0, double a, double omega0, double alpha, double tau) {
  static const double kNodes[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                                   0.9061798459386640};
  static const double kWeights[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                                     0.4786286704993665, 0.2369268850561891};
  const int pieces = std::max(1, static_cast<int>(std::ceil(tau / 0.02)));
  const double h = tau / pieces;
  Complex sum = 0.0;
  for (int p = 0; p < pieces; ++p) {
    const double mid = (p + 0.5) * h;
    for (int k = 0; k < 5; ++k) {
      const double s = mid + 0.5 * h * kNodes[k];
      const double phase = omega0 * s + 0.5 * alpha * s * s;
      sum += kWeights[k] * (v0 + a * s) * std::exp(Complex(0.0, phase));
    }
  }
  return sum * (0.5 * h);
}

}  // namespace

StatusOr<std::shared_ptr<SegmentTrajectory>> SegmentTrajectory::Create(const Pose2& T_map_vehicle_start,
                                                                       std::vector<MotionSegment> segments,
                                                                       double start_time) {
  if (segments.empty()) return Status::InvalidInput("trajectory has no segments");
  if (!T_map_vehicle_start.allFinite() || !std::isfinite(start_time)) {
    return Status::InvalidInput("trajectory start pose or time is not finite");
  }
  for (size_t i = 0; i < segments.size(); ++i) {
    const MotionSegment& s = segments[i];
    if (!(std::isfinite(s.duration) && s.duration > 0.0)) {
      return Status::InvalidInput("trajectory segment " + std::to_string(i) + ": duration must be > 0");
    }
    if (!std::isfinite(s.v0) || !std::isfinite(s.v1) || !std::isfinite(s.omega0) || !std::isfinite(s.omega1)) {
      return Status::InvalidInput("trajectory segment " + std::to_string(i) + ": non-finite speed or yaw rate");
    }
  }
  std::shared_ptr<SegmentTrajectory> t(new SegmentTrajectory());
  t->start_time_ = start_time;
  t->segments_ = std::move(segments);
  double time = start_time;
  Pose2 pose = T_map_vehicle_start;
  for (const MotionSegment& s : t->segments_) {
    t->segment_start_times_.push_back(time);
    t->segment_start_poses_.push_back(pose);
    pose = Integrate(pose, s, s.duration);
    time += s.duration;
  }
  t->end_time_ = time;
  return t;
}

Pose2 SegmentTrajectory::Integrate(const Pose2& start, const MotionSegment& s, double tau) {
  const double a = (s.v1 - s.v0) / s.duration;
  const double alpha = (s.omega1 - s.omega0) / s.duration;
  const Complex d = alpha == 0.0 ? IntegrateConstantOmega(s.v0, a, s.omega0, tau)
                                 : IntegrateRampOmega(s.v0, a, s.omega0, alpha, tau);
  const Complex rotated = d * std::exp(Complex(0.0, start.theta));
  return Pose2(start.x + rotated.real(), start.y + rotated.imag(),
               start.theta + s.omega0 * tau + 0.5 * alpha * tau * tau);
}

Pose2 SegmentTrajectory::PoseAt(double t) const {
  t = std::clamp(t, start_time_, end_time_);
  const auto it = std::upper_bound(segment_start_times_.begin(), segment_start_times_.end(), t);
  const size_t i = static_cast<size_t>(std::max<std::ptrdiff_t>(0, (it - segment_start_times_.begin()) - 1));
  const double tau = std::min(t - segment_start_times_[i], segments_[i].duration);
  return Integrate(segment_start_poses_[i], segments_[i], tau);
}

Eigen::Vector3d SegmentTrajectory::BodyVelocityAt(double t) const {
  t = std::clamp(t, start_time_, end_time_);
  const auto it = std::upper_bound(segment_start_times_.begin(), segment_start_times_.end(), t);
  const size_t i = static_cast<size_t>(std::max<std::ptrdiff_t>(0, (it - segment_start_times_.begin()) - 1));
  const MotionSegment& s = segments_[i];
  const double f = std::clamp((t - segment_start_times_[i]) / s.duration, 0.0, 1.0);
  return {s.v0 + f * (s.v1 - s.v0), 0.0, s.omega0 + f * (s.omega1 - s.omega0)};
}

TrajectoryBuilder::TrajectoryBuilder(const Pose2& T_map_vehicle_start, double start_time)
    : start_(T_map_vehicle_start), start_time_(start_time) {}

TrajectoryBuilder& TrajectoryBuilder::Add(const MotionSegment& segment) {
  segments_.push_back(segment);
  v_ = segment.v1;
  return *this;
}

TrajectoryBuilder& TrajectoryBuilder::Hold(double duration) { return Add({duration, 0.0, 0.0, 0.0, 0.0}); }

TrajectoryBuilder& TrajectoryBuilder::Straight(double duration) { return Add({duration, v_, v_, 0.0, 0.0}); }

TrajectoryBuilder& TrajectoryBuilder::StraightDistance(double distance) {
  // A zero speed gives an invalid (infinite) duration that Build() reports.
  return Straight(std::abs(distance / v_));
}

TrajectoryBuilder& TrajectoryBuilder::Ramp(double v, double duration) { return Add({duration, v_, v, 0.0, 0.0}); }

TrajectoryBuilder& TrajectoryBuilder::Arc(double omega, double duration) {
  return Add({duration, v_, v_, omega, omega});
}

TrajectoryBuilder& TrajectoryBuilder::Turn(double angle, double omega) {
  // A vehicle cannot step its yaw rate: the default ramp is a quick 0.25 s.
  return Turn(angle, omega, 0.25);
}

TrajectoryBuilder& TrajectoryBuilder::Turn(double angle, double omega, double ramp_s) {
  // The ramps turn by omega * ramp together, the constant part the rest.
  const double w = std::copysign(std::abs(omega), angle);
  const double total = std::abs(angle / w);
  const double ramp = std::min(ramp_s, total);
  const double w_peak = w;
  Add({ramp, v_, v_, 0.0, w_peak});
  if (total - ramp > 1e-9) Add({total - ramp, v_, v_, w_peak, w_peak});
  return Add({ramp, v_, v_, w_peak, 0.0});
}

double TrajectoryBuilder::duration() const {
  double d = 0.0;
  for (const MotionSegment& s : segments_) d += s.duration;
  return d;
}

StatusOr<std::shared_ptr<SegmentTrajectory>> TrajectoryBuilder::Build() const {
  return SegmentTrajectory::Create(start_, segments_, start_time_);
}

}  // namespace reflo::sim
