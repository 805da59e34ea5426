// Continuous vehicle trajectories T_map_vehicle(t) for the simulator.
//
// A trajectory is a chain of segments; in each the forward speed and the yaw
// rate vary linearly in time (acceleration ramps, arcs, yaw-rate ramps), the
// lateral body velocity is zero (a vehicle without side slip). Poses are
// continuous; accelerations may step between segments.
#ifndef REFLO_SIM_TRAJECTORY_H_
#define REFLO_SIM_TRAJECTORY_H_

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "reflo/common/status.h"
#include "reflo/core/pose2.h"

namespace reflo::sim {

class Trajectory {
 public:
  virtual ~Trajectory() = default;
  // The vehicle pose at time t (s, trajectory clock); t is clamped to
  // [start_time(), end_time()].
  virtual Pose2 PoseAt(double t) const = 0;
  // v_x, v_y (vehicle frame, m/s), omega (rad/s) at time t.
  virtual Eigen::Vector3d BodyVelocityAt(double t) const = 0;
  virtual double start_time() const = 0;  // s
  virtual double end_time() const = 0;    // s
};

// One piece of a SegmentTrajectory: over `duration` the forward speed goes
// linearly from v0 to v1 and the yaw rate from omega0 to omega1.
struct MotionSegment {
  double duration = 0.0;  // s, > 0
  double v0 = 0.0;        // m/s, forward speed at the start
  double v1 = 0.0;        // m/s, forward speed at the end
  double omega0 = 0.0;    // rad/s, yaw rate at the start
  double omega1 = 0.0;    // rad/s, yaw rate at the end
};

class SegmentTrajectory : public Trajectory {
 public:
  // Fails (kInvalidInput) for no segments, a non-positive or non-finite
  // duration, or a non-finite speed / yaw rate.
  static StatusOr<std::shared_ptr<SegmentTrajectory>> Create(const Pose2& T_map_vehicle_start,
                                                             std::vector<MotionSegment> segments,
                                                             double start_time = 0.0);
  Pose2 PoseAt(double t) const override;
  Eigen::Vector3d BodyVelocityAt(double t) const override;
  double start_time() const override { return start_time_; }
  double end_time() const override { return end_time_; }
  const std::vector<MotionSegment>& segments() const { return segments_; }

 private:
  SegmentTrajectory() = default;
  // Pose after `tau` seconds of segment i starting from `start`.
  static Pose2 Integrate(const Pose2& start, const MotionSegment& s, double tau);
  double start_time_ = 0.0;
  double end_time_ = 0.0;
  std::vector<MotionSegment> segments_;
  std::vector<double> segment_start_times_;  // s
  std::vector<Pose2> segment_start_poses_;
};

// Builds a SegmentTrajectory piece by piece, keeping speed and yaw rate
// continuous unless a segment says otherwise:
//   TrajectoryBuilder b(start_pose);
//   b.Hold(1.0).Ramp(1.4, 2.0).Straight(10.0).Arc(1.4, 0.5).Ramp(0.0, 2.0).Hold(1.0);
class TrajectoryBuilder {
 public:
  explicit TrajectoryBuilder(const Pose2& T_map_vehicle_start, double start_time = 0.0);
  // Stands still for `duration` s (speed and yaw rate are set to 0).
  TrajectoryBuilder& Hold(double duration);
  // Current speed, no turn, for `duration` s.
  TrajectoryBuilder& Straight(double duration);
  // Drives `distance` m straight at the current (non-zero) speed.
  TrajectoryBuilder& StraightDistance(double distance);
  // Speed changes linearly to v (m/s) over `duration` s, no turn.
  TrajectoryBuilder& Ramp(double v, double duration);
  // Constant speed, yaw rate `omega` (rad/s) for `duration` s.
  TrajectoryBuilder& Arc(double omega, double duration);
  // Turns by `angle` rad at yaw rate |omega| with the current speed; the yaw
  // rate ramps in and out over 0.25 s.
  TrajectoryBuilder& Turn(double angle, double omega);
  // Same with the yaw rate ramped linearly 0 -> omega and back over `ramp_s`
  // s each (yaw acceleration omega / ramp_s); a turn smaller than
  // |omega| * ramp_s ramps over |angle / omega| instead, still peaking at omega.
  TrajectoryBuilder& Turn(double angle, double omega, double ramp_s);
  // A general segment.
  TrajectoryBuilder& Add(const MotionSegment& segment);
  double speed() const { return v_; }
  double duration() const;
  StatusOr<std::shared_ptr<SegmentTrajectory>> Build() const;

 private:
  Pose2 start_;
  double start_time_ = 0.0;
  double v_ = 0.0;
  std::vector<MotionSegment> segments_;
};

}  // namespace reflo::sim

#endif  // REFLO_SIM_TRAJECTORY_H_
