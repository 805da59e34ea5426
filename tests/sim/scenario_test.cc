#include "reflo/sim/scenario.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "reflo/sim/scan_simulator.h"

namespace reflo::sim {
namespace {

TEST(ScenarioTest, UnknownNameListsTheKnownOnes) {
  auto s = MakeScenario("nope", {});
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kNotFound);
  EXPECT_NE(s.status().message().find("corridor_4.2"), std::string::npos);
}

TEST(ScenarioTest, BadParametersAreRejected) {
  ScenarioParams p;
  p.position = 9;
  EXPECT_EQ(MakeScenario("init_3", p).status().code(), StatusCode::kInvalidInput);
  p = {};
  p.duration_s = -1.0;
  EXPECT_FALSE(MakeScenario("corridor", p).ok());
  p = {};
  p.speed = NAN;
  EXPECT_FALSE(MakeScenario("corridor", p).ok());
  p = {};
  p.displacement = -0.01;
  EXPECT_FALSE(MakeScenario("displaced_10", p).ok());
}

// Every named scenario builds, has a trajectory and yields scans in which
// enough mapped reflectors are visible to localize.
TEST(ScenarioTest, EveryScenarioBuildsAndProducesScans) {
  const std::vector<std::string> names = ScenarioNames();
  for (const char* required : {"init_3", "init_4", "init_5", "corridor", "corridor_0.4", "corridor_0.7",
                               "corridor_1.4", "corridor_2.8", "corridor_4.2", "turn_2.6", "displaced_0",
                               "displaced_10", "displaced_20", "displaced_30", "recovery", "clutter", "warehouse",
                               "mount_turns", "mount_straight", "site"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), required), names.end()) << required;
  }
  for (const std::string& name : names) {
    auto s = MakeScenario(name, {});
    ASSERT_TRUE(s.ok()) << name << ": " << s.status().message();
    EXPECT_EQ(s->name, name);
    EXPECT_FALSE(s->description.empty()) << name;
    EXPECT_GE(s->map.reflectors.size(), 3u) << name;
    if (s->init_map) {
      EXPECT_GE(s->init_map->reflectors.size(), 3u) << name;
    }
    ASSERT_GT(ScanCount(*s), 10) << name;
    ScanSimulator sim(*s, 1);
    Scan scan;
    PoseRecord truth;
    for (int i = 0; i < 2; ++i) {
      ASSERT_TRUE(sim.Next(&scan, &truth)) << name;
      EXPECT_GE(truth.matched, 3) << name;
    }
  }
}

TEST(ScenarioTest, TheSoakLapEndsWhereItStartsAfterAWholeNumberOfScans) {
  // reflo soak drives the lap again and again: its end must be its start, at
  // the same speed and heading, and it must last a whole number of scans.
  auto s = MakeScenario("soak_eight", {});
  ASSERT_TRUE(s.ok()) << s.status().message();
  const Trajectory& t = *s->trajectory;
  const Pose2 a = t.PoseAt(t.start_time()), b = t.PoseAt(t.end_time());
  EXPECT_LT((a.translation() - b.translation()).norm(), 1e-6);
  EXPECT_NEAR(NormalizeAngle(a.theta - b.theta), 0.0, 1e-9);
  EXPECT_LT((t.BodyVelocityAt(t.start_time()) - t.BodyVelocityAt(t.end_time())).norm(), 1e-9);
  EXPECT_GT(t.BodyVelocityAt(t.start_time()).x(), 1.0);
  const double scans = (t.end_time() - t.start_time()) * s->scanner.rate_hz;
  EXPECT_NEAR(scans, std::round(scans), 1e-6);
  EXPECT_EQ(ScanCount(*s), static_cast<int>(std::round(scans)));
  // Both loops stay inside the hall (60 m x 40 m) and in their aisles.
  for (double time = t.start_time(); time < t.end_time(); time += 0.5) {
    const Pose2 p = t.PoseAt(time);
    EXPECT_GT(p.x, 1.0);
    EXPECT_LT(p.x, 59.0);
    EXPECT_GT(p.y, 0.5);
    EXPECT_LT(p.y, 11.5);
  }
}

TEST(ScenarioTest, InitPositionsSeeEveryReflector) {
  for (int n = 3; n <= 5; ++n) {
    for (int position = 0; position < 9; ++position) {
      ScenarioParams p;
      p.position = position;
      auto s = MakeScenario("init_" + std::to_string(n), p);
      ASSERT_TRUE(s.ok());
      ASSERT_TRUE(s->init_map.has_value());
      EXPECT_EQ(s->init_map->reflectors.size(), static_cast<size_t>(n));
      EXPECT_EQ(ScanCount(*s), 60);  // 3 s default
      ScanSimulator sim(*s, 1);
      Scan scan;
      PoseRecord truth;
      ASSERT_TRUE(sim.Next(&scan, &truth));
      EXPECT_EQ(truth.matched, n) << "init_" << n << " position " << position;
      // Each reflector is hit by several beams (needed for a centre estimate).
      for (const Reflector& r : s->world.reflectors) {
        const double d = (r.position - (truth.T_map_vehicle * s->true_mount.T_vehicle_lidar).translation()).norm();
        EXPECT_GT(d, 0.4);
        EXPECT_LT(d, 8.0);
      }
    }
  }
}

TEST(ScenarioTest, InitMapHoldsThePaperCoordinates) {
  auto s = MakeScenario("init_5", {});
  ASSERT_TRUE(s.ok());
  const double mm[5][2] = {{-1744, -652}, {1854, -1838}, {784, 676}, {-636, 757}, {-3850, -1335}};
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(s->map.reflectors[i].position.x(), mm[i][0] / 1000.0, 1e-12);
    EXPECT_NEAR(s->map.reflectors[i].position.y(), mm[i][1] / 1000.0, 1e-12);
    EXPECT_TRUE(s->map.reflectors[i].init);
  }
}

TEST(ScenarioTest, DisplacedWorldReflectorsMoveByExactlyTheAmount) {
  for (double mm : {0.0, 10.0, 20.0, 30.0}) {
    auto s = MakeScenario("displaced_" + std::to_string(static_cast<int>(mm)), {});
    ASSERT_TRUE(s.ok());
    std::map<int, Eigen::Vector2d> mapped;
    for (const Reflector& r : s->map.reflectors) mapped[r.id] = r.position;
    int moved = 0;
    for (const Reflector& r : s->world.reflectors) {
      const double d = (r.position - mapped.at(r.id)).norm();
      if (r.init) {
        EXPECT_NEAR(d, 0.0, 1e-15) << r.id;
      } else {
        EXPECT_NEAR(d, mm / 1000.0, 1e-12) << r.id;
        ++moved;
      }
    }
    EXPECT_EQ(moved, 8);
  }
  ScenarioParams p;
  p.displacement = 0.05;
  auto s = MakeScenario("displaced_10", p);
  ASSERT_TRUE(s.ok());
  EXPECT_NEAR((s->world.reflectors[2].position - s->map.reflectors[2].position).norm(), 0.05, 1e-12);
}

TEST(ScenarioTest, CorridorSpeedsAndShape) {
  for (double v : {0.4, 0.7, 1.4, 2.8, 4.2}) {
    char name[32];
    std::snprintf(name, sizeof(name), "corridor_%.1f", v);
    auto s = MakeScenario(name, {});
    ASSERT_TRUE(s.ok());
    double peak = 0.0;
    for (double t = 0.0; t < s->trajectory->end_time(); t += 0.05) {
      peak = std::max(peak, s->trajectory->BodyVelocityAt(t).x());
    }
    EXPECT_NEAR(peak, v, 1e-9) << name;
    EXPECT_EQ(s->trajectory->BodyVelocityAt(0.0).x(), 0.0);  // starts at rest
    EXPECT_NEAR(s->trajectory->BodyVelocityAt(s->trajectory->end_time()).x(), 0.0, 1e-12);
    EXPECT_EQ(s->map.reflectors.size(), 12u);
    ASSERT_TRUE(s->init_map.has_value());
    EXPECT_EQ(s->init_map->reflectors.size(), 4u);
  }
}

TEST(ScenarioTest, TurnReachesThePaperYawRate) {
  auto s = MakeScenario("turn_2.6", {});
  ASSERT_TRUE(s.ok());
  double w = 0.0, v = 0.0;
  for (double t = 0.0; t < s->trajectory->end_time(); t += 0.01) {
    w = std::max(w, s->trajectory->BodyVelocityAt(t).z());
    v = std::max(v, s->trajectory->BodyVelocityAt(t).x());
  }
  EXPECT_NEAR(w, 1.4, 1e-12);
  EXPECT_NEAR(v, 2.6, 1e-12);
  EXPECT_NEAR(s->trajectory->PoseAt(s->trajectory->end_time()).theta, kPi / 2, 1e-9);
}

TEST(ScenarioTest, ClutterHasSpuriousExtraAndMissing) {
  auto s = MakeScenario("clutter", {});
  ASSERT_TRUE(s.ok());
  EXPECT_GE(s->world.spurious.size(), 4u);
  EXPECT_GE(s->world.pillars.size(), 3u);
  std::set<int> map_ids, world_ids;
  for (const Reflector& r : s->map.reflectors) map_ids.insert(r.id);
  for (const Reflector& r : s->world.reflectors) world_ids.insert(r.id);
  int extra = 0, missing = 0;
  for (int id : world_ids) extra += map_ids.count(id) == 0;
  for (int id : map_ids) missing += world_ids.count(id) == 0;
  EXPECT_EQ(extra, 3);
  EXPECT_EQ(missing, 2);
}

TEST(ScenarioTest, LargeLayouts) {
  auto w = MakeScenario("warehouse", {});
  ASSERT_TRUE(w.ok());
  EXPECT_GE(w->map.reflectors.size(), 200u);
  auto site = MakeScenario("site", {});
  ASSERT_TRUE(site.ok());
  EXPECT_EQ(site->map.reflectors.size(), 100u);
  EXPECT_EQ(ScanCount(*site), 12000);  // 10 minutes at 20 Hz
  ScenarioParams p;
  p.duration_s = 30.0;
  auto short_site = MakeScenario("site", p);
  ASSERT_TRUE(short_site.ok());
  EXPECT_EQ(ScanCount(*short_site), 600);
  // Mount scenarios: the true LiDAR yaw differs from the nominal one.
  auto m = MakeScenario("mount_turns", {});
  ASSERT_TRUE(m.ok());
  EXPECT_NEAR(m->true_mount.T_vehicle_lidar.theta, DegToRad(2.5), 1e-12);
  EXPECT_NEAR(m->true_mount.T_vehicle_lidar.x, 0.45, 1e-12);
  EXPECT_NEAR(m->true_mount.T_vehicle_lidar.y, -0.08, 1e-12);
  EXPECT_EQ(m->nominal_mount.T_vehicle_lidar.theta, 0.0);
  // Reverse driving brings mount_turns back to where it started.
  const Pose2 a = m->trajectory->PoseAt(0.0), b = m->trajectory->PoseAt(m->trajectory->end_time());
  EXPECT_NEAR((a.translation() - b.translation()).norm(), 0.0, 1e-6);
}

TEST(ScenarioTest, DurationClipsAMovingRun) {
  ScenarioParams p;
  p.duration_s = 5.0;
  auto s = MakeScenario("corridor_1.4", p);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(ScanCount(*s), 100);
}

}  // namespace
}  // namespace reflo::sim

namespace reflo::sim {
namespace {

double SegmentDistance(const Eigen::Vector2d& p, const Segment& s) {
  const Eigen::Vector2d e = s.b - s.a;
  const double u = std::clamp((p - s.a).dot(e) / e.squaredNorm(), 0.0, 1.0);
  return (s.a + u * e - p).norm();
}

// The vehicle (reference point and LiDAR) never drives through a wall, rack,
// pillar or reflector: every trajectory keeps clear of the world.
TEST(ScenarioTest, TrajectoriesKeepClearOfTheWorld) {
  for (const std::string& name : ScenarioNames()) {
    ScenarioParams p;
    if (name == "site") p.duration_s = 200.0;  // three laps cover both loops
    auto s = MakeScenario(name, p);
    ASSERT_TRUE(s.ok());
    double clearance = 1e9;
    const double end = s->end_time > 0 ? s->end_time : s->trajectory->end_time();
    for (double t = s->trajectory->start_time(); t <= end; t += 0.1) {
      const Pose2 v = s->trajectory->PoseAt(t);
      for (const Eigen::Vector2d& q : {v.translation(), (v * s->true_mount.T_vehicle_lidar).translation()}) {
        for (const Segment& w : s->world.walls) clearance = std::min(clearance, SegmentDistance(q, w));
        for (const Segment& w : s->world.spurious) clearance = std::min(clearance, SegmentDistance(q, w));
        for (const Pillar& pl : s->world.pillars) clearance = std::min(clearance, (q - pl.center).norm() - pl.radius);
        for (const Reflector& r : s->world.reflectors) clearance = std::min(clearance, (q - r.position).norm() - r.radius);
      }
    }
    EXPECT_GT(clearance, 0.35) << name;
    RecordProperty(name + "_clearance_m", std::to_string(clearance));
  }
}

// The site's figure-of-eight laps close: the vehicle passes the lap start
// (8, 15) heading east after every lap.
TEST(ScenarioTest, SiteLapsClose) {
  auto s = MakeScenario("site", {});
  ASSERT_TRUE(s.ok());
  double closest = 1e9;
  const double lap_start = 1.0 + 1.2 / 0.8;  // hold + ramp
  for (double t = lap_start + 40.0; t < 500.0; t += 0.01) {
    const Pose2 p = s->trajectory->PoseAt(t);
    if (std::abs(p.x - 8.0) < 0.02 && std::abs(p.theta) < 0.1) closest = std::min(closest, std::abs(p.y - 15.0));
  }
  EXPECT_LT(closest, 1e-6);
}

}  // namespace
}  // namespace reflo::sim
