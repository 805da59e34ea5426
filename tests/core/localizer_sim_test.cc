// End-to-end accuracy on short simulator scenarios (reflo_sim), with
// tolerances from measured results plus a stated margin.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "reflo/core/localizer.h"
#include "reflo/sim/scan_simulator.h"
#include "reflo/sim/scenario.h"

namespace reflo {
namespace {

struct Stats {
  int scans = 0, localized = 0, false_confidence = 0;
  double max_pos = 0, sum_pos = 0, max_head = 0;
  bool has_first = false;
  Pose2 first_error;
};

Stats RunScenario(const std::string& name, sim::ScenarioParams params, int max_scans, bool use_init_map = true,
                  const LocalizerOptions& options = {}) {
  Stats st;
  auto s = sim::MakeScenario(name, params);
  EXPECT_TRUE(s.ok()) << s.status().message();
  if (!s.ok()) return st;
  auto loc = Localizer::Create(options, s->map, use_init_map && s->init_map ? &*s->init_map : nullptr,
                               s->nominal_mount.T_vehicle_lidar);
  EXPECT_TRUE(loc.ok()) << loc.status().message();
  if (!loc.ok()) return st;
  sim::ScanSimulator simulator(*s, params.seed);
  Scan scan;
  PoseRecord truth;
  while (st.scans < max_scans && simulator.Next(&scan, &truth)) {
    const LocalizationResult& r = (*loc)->Process(scan);
    ++st.scans;
    EXPECT_TRUE(r.T_map_vehicle.allFinite());
    if (!IsLocalized(r.status)) continue;
    const double dx = r.T_map_vehicle.x - truth.T_map_vehicle.x, dy = r.T_map_vehicle.y - truth.T_map_vehicle.y;
    const double dth = NormalizeAngle(r.T_map_vehicle.theta - truth.T_map_vehicle.theta);
    if (!st.has_first) {
      st.has_first = true;
      st.first_error = Pose2(dx, dy, dth);
    }
    const double pos = std::hypot(dx, dy);
    ++st.localized;
    st.sum_pos += pos;
    st.max_pos = std::max(st.max_pos, pos);
    st.max_head = std::max(st.max_head, std::abs(dth));
    if (pos > 0.10 || std::abs(dth) > DegToRad(1.0)) ++st.false_confidence;
  }
  return st;
}

TEST(LocalizerSimTest, InitializationWithFourReflectors) {
  // bench-accuracy (seed 1): X max 2.34 mm, Y max 3.39 mm, heading max 0.081 deg
  // over the 9 positions. Margin: 2x.
  for (int pos = 0; pos < 9; ++pos) {
    sim::ScenarioParams p;
    p.seed = 1 + pos;
    p.position = pos;
    p.duration_s = 0.25;
    const Stats st = RunScenario("init_4", p, 3);
    ASSERT_TRUE(st.has_first) << "position " << pos;
    EXPECT_LT(std::abs(st.first_error.x), 0.007) << pos;
    EXPECT_LT(std::abs(st.first_error.y), 0.007) << pos;
    EXPECT_LT(std::abs(st.first_error.theta), DegToRad(0.16)) << pos;
  }
}

TEST(LocalizerSimTest, CorridorAtSpeed) {
  sim::ScenarioParams p;
  p.seed = 1;
  const Stats st = RunScenario("corridor_2.8", p, 160);  // 8 s: start, ramp to 2.8 m/s
  std::printf("corridor_2.8, 160 scans: %d localized, mean %.2f mm, max %.2f mm, heading max %.3f deg\n",
              st.localized, 1e3 * st.sum_pos / std::max(1, st.localized), 1e3 * st.max_pos, RadToDeg(st.max_head));
  // Measured (seed 1): 159 of 160 localized, mean 2.37 mm, max 8.33 mm, heading max 0.080 deg. Margin: ~1.8x.
  EXPECT_GE(st.localized, 155);
  EXPECT_LT(st.sum_pos / std::max(1, st.localized), 0.005);
  EXPECT_LT(st.max_pos, 0.015);
  EXPECT_LT(st.max_head, DegToRad(0.15));
  EXPECT_EQ(st.false_confidence, 0);
}

TEST(LocalizerSimTest, ClutterGivesNoFalseConfidence) {
  sim::ScenarioParams p;
  p.seed = 2;
  const Stats st = RunScenario("clutter", p, 300);
  EXPECT_EQ(st.false_confidence, 0);
  std::printf("clutter: %d of %d localized\n", st.localized, st.scans);
  EXPECT_GE(st.localized, 290);  // measured 300 of 300 (seed 2)
}

TEST(LocalizerSimTest, GlobalInitializationInTheWarehouseIsRightOrRefused) {
  // No initialization map: the whole 300-reflector, near-regular map.
  sim::ScenarioParams p;
  p.seed = 3;
  const Stats st = RunScenario("warehouse", p, 60, /*use_init_map=*/false);
  EXPECT_EQ(st.false_confidence, 0);
  std::printf("warehouse global init: %d of %d scans localized\n", st.localized, st.scans);
  EXPECT_GT(st.localized, 0);
}

}  // namespace
}  // namespace reflo
