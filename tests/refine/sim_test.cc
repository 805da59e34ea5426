// End to end on the simulator: the online localizer over a displaced-map
// drive, the refinement, and the localizer again with the refined map. The
// refined SVD pose error must be lower than the nominal one by a margin.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "reflo/refine/front_end.h"
#include "reflo/refine/refiner.h"
#include "reflo/sim/scan_simulator.h"
#include "reflo/sim/scenario.h"

namespace reflo::refine {
namespace {

struct Drive {
  std::vector<Scan> scans;
  std::vector<PoseRecord> truth;
  std::vector<OdomSample> odometry;
};

Drive Simulate(const sim::Scenario& scenario, int max_scans) {
  Drive d;
  sim::ScanSimulator simulator(scenario, scenario.seed);
  Scan scan;
  PoseRecord truth;
  while (static_cast<int>(d.scans.size()) < max_scans && simulator.Next(&scan, &truth)) {
    d.scans.push_back(scan);
    d.truth.push_back(truth);
  }
  d.odometry = sim::SimulateOdometry(scenario, 0.0, scenario.seed + 1);
  return d;
}

RefineData RunFrontEnd(const Drive& d, const ReflectorMap& map, const ReflectorMap* init_map, const Mount& mount) {
  auto front = FrontEnd::Create(LocalizerOptions{}, map, init_map, mount, {});
  EXPECT_TRUE(front.ok()) << front.status().message();
  if (!front.ok()) return {};
  EXPECT_TRUE((*front)->BeginLog(d.odometry).ok());
  for (const Scan& s : d.scans) (*front)->Process(s);
  EXPECT_TRUE((*front)->EndLog().ok());
  return (*front)->TakeData();
}

// Mean position error of the localized scans against the truth, m.
double MeanError(const RefineData& data, const Drive& d) {
  double sum = 0.0;
  int n = 0;
  for (size_t i = 0; i < data.outcomes[0].size() && i < d.truth.size(); ++i) {
    const ScanOutcome& o = data.outcomes[0][i];
    if (!IsLocalized(o.status)) continue;
    sum += (o.T_map_vehicle.translation() - d.truth[i].T_map_vehicle.translation()).norm();
    ++n;
  }
  EXPECT_GT(n, static_cast<int>(d.truth.size()) / 2);
  return n > 0 ? sum / n : 1e9;
}

TEST(RefineSimTest, RefinedMapBeatsTheDisplacedMapForTheSvdPose) {
  sim::ScenarioParams params;
  params.seed = 3;
  auto scenario = sim::MakeScenario("displaced_30", params);
  ASSERT_TRUE(scenario.ok()) << scenario.status().message();
  // 40 s of the corridor drive keeps the test short under the sanitizers.
  const Drive drive = Simulate(*scenario, 800);
  const ReflectorMap* init_map = scenario->init_map ? &*scenario->init_map : nullptr;
  const RefineData nominal = RunFrontEnd(drive, scenario->map, init_map, scenario->nominal_mount);
  // The initialization reflectors are the surveyed, undisplaced ones: they fix the gauge.
  std::vector<int> fixed;
  for (const Reflector& r : scenario->map.reflectors) {
    if (r.init) fixed.push_back(r.id);
  }
  auto result = Refine(nominal, scenario->map, scenario->nominal_mount, fixed, RefineOptions{});
  ASSERT_TRUE(result.ok()) << result.status().message();
  const RefineData refined = RunFrontEnd(drive, result->map, init_map, result->mount);
  const double before = MeanError(nominal, drive), after = MeanError(refined, drive);
  std::printf("mean SVD pose error: nominal map %.2f mm, refined map %.2f mm\n", before * 1000, after * 1000);
  // Measured on this drive (seed 3, 800 scans): nominal 8.9-9.5 mm, refined
  // 1.4-1.5 mm mean error (two localizer revisions). Refinement must cut it by
  // at least 5 mm (measured 7.5-8.0).
  EXPECT_LT(after, before - 0.005) << "nominal " << before * 1000 << " mm, refined " << after * 1000 << " mm";
  EXPECT_LT(result->rms_after, result->rms_before);
}

}  // namespace
}  // namespace reflo::refine
