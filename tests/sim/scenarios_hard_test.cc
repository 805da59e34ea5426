// Issue 10's harder scenarios: turn_ramps, uturn_survey, corridor_exit. These
// check that each is as hard as its description says (ramps, U-turns, the
// reverse leg, weak geometry behind the vehicle, the blind stretch), from the
// trajectory's segments and the simulator's hit counts.
#include <cmath>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "reflo/sim/scan_simulator.h"
#include "reflo/sim/scenario.h"

namespace reflo::sim {
namespace {

std::shared_ptr<const SegmentTrajectory> Segments(const Scenario& s) {
  return std::dynamic_pointer_cast<const SegmentTrajectory>(s.trajectory);
}

// A yaw-rate ramp in (omega 0 -> peak) or out (peak -> 0).
struct RampIn {
  double start = 0.0;     // s
  double duration = 0.0;  // s
  double peak = 0.0;      // rad/s, signed
};

std::vector<RampIn> RampsIn(const SegmentTrajectory& t) {
  std::vector<RampIn> out;
  double time = t.start_time();
  for (const MotionSegment& m : t.segments()) {
    if (m.omega0 == 0.0 && m.omega1 != 0.0) out.push_back({time, m.duration, m.omega1});
    time += m.duration;
  }
  return out;
}

double Param(const Scenario& s, const std::string& key) {
  for (const auto& kv : s.parameters) {
    if (kv.first == key) return std::stod(kv.second);
  }
  ADD_FAILURE() << s.name << " has no parameter " << key;
  return NAN;
}

void ExpectRealisticScanner(const Scenario& s) {
  EXPECT_GT(s.scanner.drop_probability, 0.0) << s.name;
  EXPECT_GE(s.scanner.drop_burst_max, 3) << s.name;
  EXPECT_GT(s.scanner.drop_burst_probability, 0.0) << s.name;
  EXPECT_NE(s.scanner.rate_error, 0.0) << s.name;
  EXPECT_GT(s.scanner.mixed_pixel_footprint_beams, 0.0) << s.name;
  ASSERT_TRUE(s.init_map.has_value()) << s.name;
  EXPECT_GE(s.init_map->reflectors.size(), 4u) << s.name;
  EXPECT_GE(s.world.walls.size(), 4u) << s.name;
}

TEST(HardScenarioTest, TurnRampsRampsTheYawRateAtEveryCorner) {
  auto s = MakeScenario("turn_ramps", {});
  ASSERT_TRUE(s.ok()) << s.status().message();
  ExpectRealisticScanner(*s);
  const auto t = Segments(*s);
  ASSERT_TRUE(t);
  const std::vector<RampIn> ramps = RampsIn(*t);
  int left = 0, right = 0;
  for (const RampIn& r : ramps) {
    EXPECT_NEAR(r.duration, 0.3, 1e-12);
    EXPECT_NEAR(std::abs(r.peak), 1.4, 1e-12);
    // Linear: 0 at the start, half way at 0.15 s, the peak at 0.3 s; at 2.6 m/s.
    EXPECT_NEAR(t->BodyVelocityAt(r.start).z(), 0.0, 1e-12);
    EXPECT_NEAR(t->BodyVelocityAt(r.start + 0.15).z(), 0.5 * r.peak, 1e-9);
    EXPECT_NEAR(t->BodyVelocityAt(r.start + 0.3).z(), r.peak, 1e-9);
    EXPECT_NEAR(t->BodyVelocityAt(r.start + 0.15).x(), 2.6, 1e-12);
    (r.peak > 0 ? left : right) += 1;
  }
  // Six 90 deg corners (2 left, 4 right) and the S-bend's two 45 deg turns.
  EXPECT_EQ(ramps.size(), 8u);
  EXPECT_EQ(left, 3);
  EXPECT_EQ(right, 5);
  // The S-bend: a right turn's ramp out followed at once by a left turn's ramp in.
  int s_bends = 0;
  const auto& segs = t->segments();
  for (size_t i = 0; i + 1 < segs.size(); ++i) {
    if (segs[i].omega0 < 0.0 && segs[i].omega1 == 0.0 && segs[i + 1].omega0 == 0.0 && segs[i + 1].omega1 > 0.0) {
      ++s_bends;
    }
  }
  EXPECT_EQ(s_bends, 1);
  const double duration = s->end_time - t->start_time();
  EXPECT_GT(duration, 20.0);
  EXPECT_LT(duration, 40.0);
  EXPECT_EQ(Param(*s, "speed"), 2.6);
  EXPECT_EQ(Param(*s, "yaw_ramp_s"), 0.3);
  // Speed and ramp are parameters.
  ScenarioParams p;
  p.speed = 2.0;
  p.yaw_ramp_s = 0.5;
  auto slower = MakeScenario("turn_ramps", p);
  ASSERT_TRUE(slower.ok()) << slower.status().message();
  for (const RampIn& r : RampsIn(*Segments(*slower))) {
    EXPECT_NEAR(r.duration, 0.5, 1e-12);
    EXPECT_NEAR(Segments(*slower)->BodyVelocityAt(r.start).x(), 2.0, 1e-12);
  }
  // Too fast for the hall's aisles: refused, not built into the walls.
  p.speed = 9.0;
  EXPECT_EQ(MakeScenario("turn_ramps", p).status().code(), StatusCode::kInvalidInput);
}

TEST(HardScenarioTest, UturnSurveyHasUTurnsLegsAndAReverseLeg) {
  auto s = MakeScenario("uturn_survey", {});
  ASSERT_TRUE(s.ok()) << s.status().message();
  ExpectRealisticScanner(*s);
  const auto t = Segments(*s);
  ASSERT_TRUE(t);
  const std::vector<RampIn> ramps = RampsIn(*t);
  ASSERT_EQ(ramps.size(), 2u);
  EXPECT_GT(ramps[0].peak, 0.0);  // left at the east end
  EXPECT_LT(ramps[1].peak, 0.0);  // right at the west end
  for (const RampIn& r : ramps) {
    EXPECT_NEAR(r.duration, 0.3, 1e-12);
    EXPECT_GE(std::abs(r.peak), 0.7);
    EXPECT_LE(std::abs(r.peak), 1.0);
    // A U-turn: the heading changes by 180 deg between the ramp in and its ramp out.
    const double turn = std::abs(kPi / r.peak) + r.duration;
    EXPECT_NEAR(std::abs(NormalizeAngle(t->PoseAt(r.start + turn).theta - t->PoseAt(r.start).theta)), kPi, 1e-9);
    // Radius v / omega: 1.25 m.
    EXPECT_NEAR(t->BodyVelocityAt(r.start + 0.5 * turn).x() / std::abs(r.peak), 1.25, 1e-12);
  }
  double forward_legs = 0, reverse = 0, min_speed = 0;
  for (const MotionSegment& m : t->segments()) {
    if (m.omega0 == 0.0 && m.omega1 == 0.0 && m.v0 > 0.0 && m.v1 == m.v0 && m.v0 * m.duration >= 20.0) ++forward_legs;
    if (m.v0 <= 0.0 && m.v1 <= 0.0) reverse += -0.5 * (m.v0 + m.v1) * m.duration;
    min_speed = std::min(min_speed, std::min(m.v0, m.v1));
  }
  EXPECT_EQ(forward_legs, 3);
  EXPECT_NEAR(reverse, 12.0, 1e-9);
  EXPECT_EQ(min_speed, -1.0);
  const double duration = s->end_time - t->start_time();
  EXPECT_GT(duration, 60.0);
  EXPECT_LT(duration, 120.0);
}

// Per scan: the mapped reflectors in view, as (range, bearing from the
// vehicle's heading, beams) from the simulator's hit counts.
struct InView {
  double range, bearing;
  int beams;
};

TEST(HardScenarioTest, CorridorExitSeesOnlyWeakReflectorsBehindThenNothingThenHallB) {
  auto s = MakeScenario("corridor_exit", {});
  ASSERT_TRUE(s.ok()) << s.status().message();
  ExpectRealisticScanner(*s);
  ScanSimulator sim(*s, 1);
  Scan scan;
  PoseRecord truth;
  int weak = 0, weak_run = 0, longest_weak_run = 0, blind = 0, longest_blind = 0;
  int regained_after_blind = 0;
  bool in_blind = false;
  double reverse_weak = 0;
  while (sim.Next(&scan, &truth)) {
    const Pose2 lidar = truth.T_map_vehicle * s->true_mount.T_vehicle_lidar;
    std::vector<InView> in_view;
    for (int i : sim.visible_reflectors()) {
      const Eigen::Vector2d d = s->world.reflectors[i].position - lidar.translation();
      in_view.push_back({d.norm(), NormalizeAngle(std::atan2(d.y(), d.x()) - truth.T_map_vehicle.theta),
                         sim.hit_counts()[i]});
    }
    // Every reflector of the world is mapped here, so in_view.size() == matched.
    ASSERT_EQ(static_cast<int>(in_view.size()), truth.matched);
    bool all_weak = truth.matched >= 3;
    for (const InView& v : in_view) {
      all_weak = all_weak && std::abs(v.bearing) > kPi / 2 && v.range >= 8.0 && v.range <= 15.0 && v.beams <= 2;
    }
    weak += all_weak;
    weak_run = all_weak ? weak_run + 1 : 0;
    longest_weak_run = std::max(longest_weak_run, weak_run);
    if (all_weak && s->trajectory->BodyVelocityAt(truth.stamp - s->start_stamp).x() < 0.0) ++reverse_weak;
    if (truth.matched <= 2) {
      ++blind;
      in_blind = true;
    } else {
      if (in_blind && blind >= 100) ++regained_after_blind;  // >= 5 s blind, then 3+ in view
      longest_blind = std::max(longest_blind, blind);
      blind = 0;
      in_blind = false;
    }
  }
  // Measured (seed 1): 131 such scans, the longest run 62 (3.1 s), 66 of them
  // in reverse; the longest blind stretch 300 scans (15 s); two blind
  // stretches, each followed by 3+ in view. Margin ~1.3x.
  RecordProperty("weak_scans", weak);
  RecordProperty("longest_weak_run", longest_weak_run);
  RecordProperty("reverse_weak", static_cast<int>(reverse_weak));
  RecordProperty("longest_blind", longest_blind);
  EXPECT_GE(weak, 100);
  EXPECT_GE(longest_weak_run, 45);
  EXPECT_GE(reverse_weak, 45);
  EXPECT_GE(longest_blind, 200);
  EXPECT_EQ(regained_after_blind, 2);
  EXPECT_GT(sim.scans_dropped(), 0);
}

TEST(HardScenarioTest, DropsAboutOnePercentOfRevolutions) {
  for (const char* name : {"turn_ramps", "uturn_survey", "corridor_exit"}) {
    auto s = MakeScenario(name, {});
    ASSERT_TRUE(s.ok());
    ScanSimulator sim(*s, 1);
    Scan scan;
    PoseRecord truth;
    while (sim.Next(&scan, &truth)) {
    }
    const double share = static_cast<double>(sim.scans_dropped()) / ScanCount(*s);
    // Expected 1.1 %; measured (seed 1) 1.6, 1.2, 1.5 %. Over 635-2199
    // revolutions (about 5-20 drop events) the share varies a lot: 0.3-2.5 %.
    EXPECT_GT(share, 0.003) << name;
    EXPECT_LT(share, 0.025) << name;
    RecordProperty(std::string(name) + "_dropped", sim.scans_dropped());
  }
}

}  // namespace
}  // namespace reflo::sim
