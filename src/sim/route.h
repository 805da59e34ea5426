// Drives a TrajectoryBuilder along straight legs that meet at corners: each
// turn is placed so that the path runs exactly on the legs before and after
// it, whatever the speed, yaw rate and yaw-rate ramp (scenarios_hard.cc).
#ifndef REFLO_SRC_SIM_ROUTE_H_
#define REFLO_SRC_SIM_ROUTE_H_

#include <Eigen/Core>

#include "reflo/common/status.h"
#include "reflo/sim/trajectory.h"

namespace reflo::sim::internal {

// The pose change over a Turn(angle, omega, ramp_s) at forward speed v, in
// the frame of the vehicle at the turn's start.
Pose2 TurnDisplacement(double v, double angle, double omega, double ramp_s);

class Route {
 public:
  // The builder's vehicle is at `at` heading `heading` (rad) when the route starts.
  Route(TrajectoryBuilder* b, const Eigen::Vector2d& at, double heading, double omega, double ramp_s);

  // Speed changes linearly to v (m/s) over `duration` s, straight on.
  void Ramp(double v, double duration);
  // Straight on at the current speed for `distance` m of travel (backwards when reversing).
  void Straight(double distance);
  // Drives on to where a turn onto the leg `corner` -> `next` must start, and
  // turns (corner must lie ahead on the current line).
  void Corner(const Eigen::Vector2d& corner, const Eigen::Vector2d& next);
  // A turn by `angle` rad right here (S-bends), not aligned to any leg.
  void Turn(double angle);
  // Drives on and stops (deceleration `decel` m/s^2) with the reference point
  // `distance` m of travel further on.
  void StopAfter(double distance, double decel);

  const Eigen::Vector2d& at() const { return at_; }
  double heading() const { return heading_; }
  // Not ok when a leg was too short for the turns at its ends (speed too high
  // for the layout).
  const Status& status() const { return status_; }

 private:
  void Move(const Pose2& relative);
  TrajectoryBuilder* b_;
  Eigen::Vector2d at_;
  double heading_;
  double omega_;
  double ramp_s_;
  Status status_ = Status::Ok();
};

}  // namespace reflo::sim::internal

#endif  // REFLO_SRC_SIM_ROUTE_H_
