#include "route.h"

#include <cmath>
#include <string>

namespace reflo::sim::internal {

Pose2 TurnDisplacement(double v, double angle, double omega, double ramp_s) {
  // Integrated by the trajectory itself, so the fit matches what is driven.
  TrajectoryBuilder t{Pose2()};
  t.Add({1.0, v, v, 0.0, 0.0});
  t.Turn(angle, omega, ramp_s);
  auto traj = t.Build();
  if (!traj.ok()) return Pose2(NAN, NAN, NAN);
  return Pose2(v, 0.0, 0.0).inverse() * (*traj)->PoseAt((*traj)->end_time());
}

Route::Route(TrajectoryBuilder* b, const Eigen::Vector2d& at, double heading, double omega, double ramp_s)
    : b_(b), at_(at), heading_(heading), omega_(omega), ramp_s_(ramp_s) {}

void Route::Move(const Pose2& relative) {
  const Pose2 now = Pose2(at_.x(), at_.y(), heading_) * relative;
  at_ = now.translation();
  heading_ = now.theta;
}

void Route::Ramp(double v, double duration) {
  const double distance = 0.5 * (b_->speed() + v) * duration;  // signed
  b_->Ramp(v, duration);
  Move(Pose2(distance, 0.0, 0.0));
}

void Route::Straight(double distance) {
  if (!(distance > 0.0)) {
    if (status_.ok()) status_ = Status::InvalidInput("a straight of " + std::to_string(distance) + " m");
    return;
  }
  b_->StraightDistance(distance);
  Move(Pose2(std::copysign(distance, b_->speed()), 0.0, 0.0));
}

void Route::Corner(const Eigen::Vector2d& corner, const Eigen::Vector2d& next) {
  const Eigen::Vector2d out = next - corner;
  const double angle = NormalizeAngle(std::atan2(out.y(), out.x()) - heading_);
  // The turn's end lies on the outgoing leg: where that line crosses the
  // incoming one is `before` ahead of the turn's start.
  const Pose2 d = TurnDisplacement(b_->speed(), angle, omega_, ramp_s_);
  const double after = d.y / std::sin(d.theta);
  const double before = d.x - after * std::cos(d.theta);
  const Eigen::Vector2d dir(std::cos(heading_), std::sin(heading_));
  Straight((corner - at_).dot(dir) - before);
  Turn(angle);
}

void Route::Turn(double angle) {
  const Pose2 d = TurnDisplacement(b_->speed(), angle, omega_, ramp_s_);
  b_->Turn(angle, omega_, ramp_s_);
  Move(d);
}

void Route::StopAfter(double distance, double decel) {
  const double v = std::abs(b_->speed());
  const double ramp_time = v / decel;
  Straight(distance - 0.5 * v * ramp_time);
  Ramp(0.0, ramp_time);
}

}  // namespace reflo::sim::internal
