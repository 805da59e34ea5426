// The survey's front end on the simulator's regular warehouse (survey_warehouse,
// 300 reflectors, racks whose two faces are 1.29 m apart): no loop closure onto
// a rack's other face. Seed 3 made one at 155.5 s in the U-turn at an aisle's
// end: 5 landmarks of the next face locked, a 1.29 m shift, while the track,
// 28 mm off, matched 12 detections; the map then held 54 reflectors that are
// not real.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "reflo/sim/scan_simulator.h"
#include "reflo/sim/scenario.h"
#include "reflo/survey/slam_front_end.h"

namespace reflo::survey {
namespace {

TEST(SurveyFrontEndSim, NoClosureOntoTheOtherFaceOfARack) {
  sim::ScenarioParams params;
  params.seed = 3;
  auto s = sim::MakeScenario("survey_warehouse", params);
  ASSERT_TRUE(s.ok()) << s.status().message();
  sim::ScanSimulator simulator(*s, 3);
  Scan scan;
  PoseRecord truth;
  ASSERT_TRUE(simulator.Next(&scan, &truth));
  Mount mount;
  mount.T_vehicle_lidar = s->nominal_mount.T_vehicle_lidar;
  auto fe = SlamFrontEnd::Create(LocalizerOptions{}, SlamOptions{}, mount, truth.T_map_vehicle);
  ASSERT_TRUE(fe.ok()) << fe.status().message();
  (*fe)->BeginLog(sim::SimulateOdometry(*s, 0.0, 3));
  // Up to 170 s: past the aisle end where the false closure was made.
  const double t_end = scan.stamp + 170.0;
  double max_error = 0.0;
  do {
    (*fe)->ProcessScan(scan);
    const Pose2& T = (*fe)->track().back().T_map_vehicle;
    max_error = std::max(max_error, (T.translation() - truth.T_map_vehicle.translation()).norm());
  } while (simulator.Next(&scan, &truth) && scan.stamp < t_end);
  std::printf("survey_warehouse seed 3, first 170 s: %zu loop closures, front-end error max %.1f mm\n",
              (*fe)->closures().size(), 1e3 * max_error);
  // Measured: no closure, 87.9 mm max (with the closure: 1.41 m). Margin for the
  // drift: 0.2 m, well under the 1.29 m of the alias.
  EXPECT_TRUE((*fe)->closures().empty());
  EXPECT_LT(max_error, 0.2);
}

}  // namespace
}  // namespace reflo::survey
