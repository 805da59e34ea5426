#include "reflo/sim/trajectory.h"

#include <cmath>

#include <gtest/gtest.h>

namespace reflo::sim {
namespace {

std::shared_ptr<SegmentTrajectory> Make(const Pose2& start, std::vector<MotionSegment> segs) {
  auto t = SegmentTrajectory::Create(start, std::move(segs));
  EXPECT_TRUE(t.ok()) << t.status().message();
  return *t;
}

TEST(TrajectoryTest, StraightConstantSpeedIsLinear) {
  auto t = Make(Pose2(1.0, 2.0, 0.5), {{10.0, 1.5, 1.5, 0.0, 0.0}});
  const Pose2 p = t->PoseAt(4.0);
  EXPECT_NEAR(p.x, 1.0 + 6.0 * std::cos(0.5), 1e-12);
  EXPECT_NEAR(p.y, 2.0 + 6.0 * std::sin(0.5), 1e-12);
  EXPECT_NEAR(p.theta, 0.5, 1e-15);
}

TEST(TrajectoryTest, RampIsQuadratic) {
  auto t = Make(Pose2(), {{2.0, 0.0, 2.0, 0.0, 0.0}});  // a = 1 m/s^2
  EXPECT_NEAR(t->PoseAt(1.5).x, 0.5 * 1.5 * 1.5, 1e-12);
  EXPECT_NEAR(t->BodyVelocityAt(1.5).x(), 1.5, 1e-12);
}

TEST(TrajectoryTest, ConstantArcIsACircle) {
  const double v = 2.6, w = 1.4, r = v / w;
  auto t = Make(Pose2(), {{3.0, v, v, w, w}});
  for (double time : {0.001, 0.02, 0.5, 1.1, 2.9}) {
    const Pose2 p = t->PoseAt(time);
    EXPECT_NEAR(p.x, r * std::sin(w * time), 1e-12) << time;
    EXPECT_NEAR(p.y, r * (1.0 - std::cos(w * time)), 1e-12) << time;
    EXPECT_NEAR(p.theta, NormalizeAngle(w * time), 1e-12);
  }
}

// The pose's time derivative must equal the body velocity rotated into the
// map frame, for every segment type (checks both integrators).
TEST(TrajectoryTest, DerivativeMatchesBodyVelocity) {
  auto t = Make(Pose2(0.3, -0.2, 2.0), {{1.0, 0.0, 2.0, 0.0, 0.0},
                                        {1.0, 2.0, 2.0, 0.0, 1.2},   // yaw-rate ramp
                                        {1.0, 2.0, 1.0, 1.2, 1.2},   // decelerating arc
                                        {1.0, 1.0, -1.0, 1.2, -0.5}});  // both ramp, reverses
  const double h = 1e-6;
  for (double time = 0.05; time < 4.0; time += 0.173) {
    const Pose2 a = t->PoseAt(time - h), b = t->PoseAt(time + h);
    const Eigen::Vector3d v = t->BodyVelocityAt(time);
    const Pose2 p = t->PoseAt(time);
    const double vx = (b.x - a.x) / (2 * h), vy = (b.y - a.y) / (2 * h);
    // Measured: finite-difference error about 1e-9 here; margin x100.
    EXPECT_NEAR(vx, v.x() * std::cos(p.theta), 1e-7) << time;
    EXPECT_NEAR(vy, v.x() * std::sin(p.theta), 1e-7) << time;
    EXPECT_NEAR(NormalizeAngle(b.theta - a.theta) / (2 * h), v.z(), 1e-7) << time;
  }
}

TEST(TrajectoryTest, ContinuousAtSegmentBoundaries) {
  auto t = Make(Pose2(), {{1.0, 1.0, 1.0, 0.0, 0.8}, {0.7, 1.0, 1.0, 0.8, 0.8}, {1.0, 1.0, 0.0, 0.8, 0.0}});
  for (double boundary : {1.0, 1.7}) {
    const Pose2 a = t->PoseAt(boundary - 1e-9), b = t->PoseAt(boundary + 1e-9);
    EXPECT_NEAR(a.x, b.x, 1e-8);
    EXPECT_NEAR(a.y, b.y, 1e-8);
    EXPECT_NEAR(a.theta, b.theta, 1e-8);
  }
  EXPECT_DOUBLE_EQ(t->end_time(), 2.7);
}

TEST(TrajectoryTest, TurnEndsAtTheRequestedHeading) {
  TrajectoryBuilder b(Pose2(0, 0, 0.0));
  b.Ramp(2.6, 2.6).Turn(kPi / 2, 1.4).Straight(1.0);
  auto t = b.Build();
  ASSERT_TRUE(t.ok());
  EXPECT_NEAR((*t)->PoseAt((*t)->end_time()).theta, kPi / 2, 1e-12);
  // Peak yaw rate is the requested one.
  double peak = 0.0;
  for (double time = 0.0; time < (*t)->end_time(); time += 0.01) {
    peak = std::max(peak, (*t)->BodyVelocityAt(time).z());
  }
  EXPECT_NEAR(peak, 1.4, 1e-12);
}

TEST(TrajectoryTest, TurnWithRampRisesLinearlyOverTheRampTime) {
  TrajectoryBuilder b(Pose2(0, 0, 0.0));
  b.Ramp(2.6, 2.6).Turn(-kPi / 2, 1.4, 0.3).Straight(1.0);
  auto t = b.Build();
  ASSERT_TRUE(t.ok());
  EXPECT_NEAR((*t)->PoseAt((*t)->end_time()).theta, -kPi / 2, 1e-12);
  // The turn starts at 2.6 s: the yaw rate is -1.4 * s / 0.3 s into it, then
  // holds at -1.4 rad/s, then falls back to 0 over the last 0.3 s.
  const double turn_time = (kPi / 2) / 1.4;
  for (double s : {0.0, 0.1, 0.2, 0.3}) EXPECT_NEAR((*t)->BodyVelocityAt(2.6 + s).z(), -1.4 * s / 0.3, 1e-12);
  EXPECT_NEAR((*t)->BodyVelocityAt(2.6 + 0.5 * (turn_time + 0.3)).z(), -1.4, 1e-12);
  EXPECT_NEAR((*t)->BodyVelocityAt(2.6 + turn_time + 0.15).z(), -0.7, 1e-12);
  EXPECT_NEAR((*t)->BodyVelocityAt(2.6 + turn_time + 0.3).z(), 0.0, 1e-12);
  // The old two-argument Turn is the 0.25 s ramp.
  TrajectoryBuilder a{Pose2()}, c{Pose2()};
  a.Ramp(1.0, 1.0).Turn(1.0, 0.8);
  c.Ramp(1.0, 1.0).Turn(1.0, 0.8, 0.25);
  auto ta = a.Build(), tc = c.Build();
  ASSERT_TRUE(ta.ok() && tc.ok());
  ASSERT_EQ((*ta)->segments().size(), (*tc)->segments().size());
  for (size_t i = 0; i < (*ta)->segments().size(); ++i) {
    EXPECT_EQ((*ta)->segments()[i].duration, (*tc)->segments()[i].duration);
    EXPECT_EQ((*ta)->segments()[i].omega1, (*tc)->segments()[i].omega1);
  }
}

TEST(TrajectoryTest, ReverseLapRetracesTheForwardLap) {
  TrajectoryBuilder f(Pose2(0, 0, 0));
  f.Ramp(1.0, 1.0).Straight(2.0).Turn(kPi / 2, 0.5).Straight(1.0).Ramp(0.0, 1.0);
  auto fwd = f.Build();
  ASSERT_TRUE(fwd.ok());
  const Pose2 end = (*fwd)->PoseAt((*fwd)->end_time());
  TrajectoryBuilder r(end);
  r.Ramp(-1.0, 1.0).Straight(1.0).Turn(-kPi / 2, 0.5).Straight(2.0).Ramp(0.0, 1.0);
  auto rev = r.Build();
  ASSERT_TRUE(rev.ok());
  const Pose2 back = (*rev)->PoseAt((*rev)->end_time());
  EXPECT_NEAR(back.x, 0.0, 1e-9);
  EXPECT_NEAR(back.y, 0.0, 1e-9);
  EXPECT_NEAR(back.theta, 0.0, 1e-12);
}

TEST(TrajectoryTest, RejectsBadSegments) {
  EXPECT_FALSE(SegmentTrajectory::Create(Pose2(), {}).ok());
  EXPECT_FALSE(SegmentTrajectory::Create(Pose2(), {{0.0, 1, 1, 0, 0}}).ok());
  EXPECT_FALSE(SegmentTrajectory::Create(Pose2(), {{-1.0, 1, 1, 0, 0}}).ok());
  EXPECT_FALSE(SegmentTrajectory::Create(Pose2(), {{1.0, NAN, 1, 0, 0}}).ok());
  TrajectoryBuilder b{Pose2()};
  b.StraightDistance(3.0);  // at zero speed: infinite duration
  EXPECT_FALSE(b.Build().ok());
}

TEST(TrajectoryTest, ClampsOutsideItsSpan) {
  auto t = Make(Pose2(), {{1.0, 1.0, 1.0, 0.0, 0.0}});
  EXPECT_DOUBLE_EQ(t->PoseAt(-5.0).x, 0.0);
  EXPECT_NEAR(t->PoseAt(7.0).x, 1.0, 1e-15);
}

}  // namespace
}  // namespace reflo::sim
