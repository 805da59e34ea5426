// Writes a scenario's files into a folder (the contract other parts read):
//   scans.log (native scan log), map.yaml, init_map.yaml (when the scenario has
//   one), truth.csv (pose CSV of the vehicle at each last-beam time), true_map.yaml
//   (true reflector centres of the world), mount.yaml (nominal), true_mount.yaml,
//   odom.csv, scenario.yaml (name, seed, description, parameters).
// Every file is written atomically.
#ifndef REFLO_SIM_WRITE_SCENARIO_H_
#define REFLO_SIM_WRITE_SCENARIO_H_

#include <string>

#include "reflo/common/status.h"
#include "reflo/sim/scenario.h"

namespace reflo::sim {

// max_scans <= 0: every revolution. Creates `dir` if missing. Odometry covers
// the same time span as the scans written. *scans_written (when given) is the
// number of scans written: fewer than ScanCount() when the scanner drops some.
Status WriteScenario(const Scenario& scenario, const std::string& dir, int max_scans = 0,
                     int* scans_written = nullptr);

}  // namespace reflo::sim

#endif  // REFLO_SIM_WRITE_SCENARIO_H_
