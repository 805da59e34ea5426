// The refinement's keyframe selection: the per-reflector floor
// (min_reflector_keyframes) adds keyframes where reflectors are few, and only
// there.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <vector>

#include "reflo/refine/front_end.h"
#include "reflo/sim/scan_simulator.h"
#include "reflo/sim/scenario.h"

namespace reflo::refine {
namespace {

RefineData RunFrontEnd(const sim::Scenario& scenario, int max_scans, const FrontEndOptions& options) {
  sim::ScanSimulator simulator(scenario, scenario.seed);
  const ReflectorMap* init_map = scenario.init_map ? &*scenario.init_map : nullptr;
  auto front = FrontEnd::Create(LocalizerOptions{}, scenario.map, init_map, scenario.nominal_mount, options);
  EXPECT_TRUE(front.ok()) << front.status().message();
  if (!front.ok()) return {};
  EXPECT_TRUE((*front)->BeginLog(sim::SimulateOdometry(scenario, 0.0, scenario.seed + 1)).ok());
  Scan scan;
  PoseRecord truth;
  for (int i = 0; i < max_scans && simulator.Next(&scan, &truth); ++i) (*front)->Process(scan);
  EXPECT_TRUE((*front)->EndLog().ok());
  return (*front)->TakeData();
}

std::map<int, int> KeyframesPerReflector(const RefineData& d) {
  std::map<int, int> n;
  for (const Observation& o : d.observations) {
    if (o.map_id >= 0) ++n[o.map_id];
  }
  return n;
}

TEST(FrontEndKeyframesTest, AFloorPerReflectorFillsTheSparseCorridor) {
  sim::ScenarioParams params;
  auto scenario = sim::MakeScenario("displaced_0", params);
  ASSERT_TRUE(scenario.ok()) << scenario.status().message();
  FrontEndOptions spaced;  // 0.2 m only
  spaced.min_reflector_keyframes = 0;
  FrontEndOptions floored;
  floored.min_reflector_keyframes = 100;
  const RefineData a = RunFrontEnd(*scenario, 600, spaced);
  const RefineData b = RunFrontEnd(*scenario, 600, floored);
  ASSERT_GT(a.keyframes.size(), 10u);
  std::printf("keyframes: %zu at 0.2 m, %zu with a floor of 100 per reflector\n", a.keyframes.size(),
              b.keyframes.size());
  // 30 s at 0.4 m/s. Measured: 55 keyframes at 0.2 m, 254 with the floor (4.6x; margin: 3x).
  EXPECT_GT(b.keyframes.size(), 3 * a.keyframes.size()) << a.keyframes.size() << " -> " << b.keyframes.size();
  // Every reflector reaches the floor, or was seen in every keyframe it could be.
  const std::map<int, int> per = KeyframesPerReflector(b);
  for (const auto& [id, n] : KeyframesPerReflector(a)) {
    EXPECT_GE(per.at(id), std::min(100, 3 * n)) << "reflector " << id;
  }
  // No two keyframes closer than min_keyframe_distance.
  for (size_t k = 1; k < b.keyframes.size(); ++k) {
    const double d = (b.keyframes[k].T_map_vehicle.translation() - b.keyframes[k - 1].T_map_vehicle.translation()).norm();
    EXPECT_GE(d, floored.min_keyframe_distance - 1e-9) << "keyframe " << k;
  }
}

TEST(FrontEndKeyframesTest, TheDefaultFloorSparesADenseSite) {
  // The default floor (1000) applies only to scans that match at most
  // sparse_view_matched (15) reflectors: the site's scans match about 31, so
  // it keeps the keyframes of the 0.2 m spacing alone (measured: the same
  // 5,223 over the whole site), while the corridor (about 11) gains them.
  sim::ScenarioParams params;
  auto site = sim::MakeScenario("site", params);
  ASSERT_TRUE(site.ok()) << site.status().message();
  FrontEndOptions spaced;
  spaced.min_reflector_keyframes = 0;
  const FrontEndOptions defaults;
  const RefineData a = RunFrontEnd(*site, 600, spaced);
  const RefineData b = RunFrontEnd(*site, 600, defaults);
  std::printf("site, 600 scans: %zu keyframes at 0.2 m, %zu with the default floor\n", a.keyframes.size(),
              b.keyframes.size());
  ASSERT_GT(a.keyframes.size(), 10u);
  EXPECT_EQ(b.keyframes.size(), a.keyframes.size());
  FrontEndOptions everywhere;
  everywhere.sparse_view_matched = 1000;  // the floor on every scan, as before the sparse-view condition
  EXPECT_GT(RunFrontEnd(*site, 600, everywhere).keyframes.size(), a.keyframes.size() + 10);
  auto corridor = sim::MakeScenario("displaced_0", params);
  ASSERT_TRUE(corridor.ok()) << corridor.status().message();
  EXPECT_GT(RunFrontEnd(*corridor, 600, defaults).keyframes.size(),
            3 * RunFrontEnd(*corridor, 600, spaced).keyframes.size());
}

}  // namespace
}  // namespace reflo::refine
