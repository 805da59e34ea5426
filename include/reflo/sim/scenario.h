// Named simulation scenarios after the SORLA paper's Section 3 experiments.
#ifndef REFLO_SIM_SCENARIO_H_
#define REFLO_SIM_SCENARIO_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "reflo/common/status.h"
#include "reflo/core/types.h"
#include "reflo/sim/scanner_model.h"
#include "reflo/sim/trajectory.h"
#include "reflo/sim/world.h"

namespace reflo::sim {

// Wheel odometry errors (interfaces.md section 8).
struct OdometryNoise {
  double rate_hz = 50.0;          // samples per second
  double v_sigma = 0.005;         // m/s, white noise on the forward speed
  double omega_sigma = 0.002;     // rad/s, white noise on the yaw rate
  double v_scale_error = 0.01;    // relative: measured v = (1 + e) * true v
  double omega_scale_error = 0.0; // relative
  double omega_bias = 0.0;        // rad/s
};

struct Scenario {
  std::string name;
  std::string description;
  World world;                         // the truth
  ReflectorMap map;                    // handed to the localizer (navigation map)
  std::optional<ReflectorMap> init_map;  // initialization map, when the scenario has one
  Mount true_mount;                    // T_vehicle_lidar used by the simulation
  Mount nominal_mount;                 // what the user believes (mount.yaml)
  ScannerModel scanner;
  std::shared_ptr<const Trajectory> trajectory;  // trajectory clock: seconds from start
  // s, trajectory clock: scans and odometry stop here (<= trajectory->end_time();
  // ScenarioParams::duration_s shortens a run this way). <= 0: the trajectory's end.
  double end_time = 0.0;
  OdometryNoise odometry;
  double start_stamp = 1700000000.0;   // s, scan-log clock at trajectory time 0
  uint64_t seed = 1;
  // The parameters actually used, for scenario.yaml (name, value as text).
  std::vector<std::pair<std::string, std::string>> parameters;
};

struct ScenarioParams {
  uint64_t seed = 1;                     // world randomness (displacements, clutter) and noise
  double duration_s = 0.0;               // s; 0: scenario default (static and "site" scenarios honour it)
  int position = 0;                      // init_N: static pose 0..8
  double speed = 0.0;                    // m/s; 0: scenario default
  std::optional<double> displacement;    // m; unset: scenario default (displaced_N: N mm)
  // s, how long the yaw rate takes to ramp in or out at a corner; 0: scenario
  // default (turn_ramps, uturn_survey, corridor_exit: 0.3 s; the others ignore it).
  double yaw_ramp_s = 0.0;
  Status Validate() const;
};

// Every scenario name MakeScenario accepts.
std::vector<std::string> ScenarioNames();
// kNotFound for an unknown name (the message lists the names), kInvalidInput
// for a bad parameter (position out of 0..8, negative duration, ...).
StatusOr<Scenario> MakeScenario(const std::string& name, const ScenarioParams& params);

// Number of complete revolutions the scenario yields (last beam <= trajectory end).
int ScanCount(const Scenario& scenario);

}  // namespace reflo::sim

#endif  // REFLO_SIM_SCENARIO_H_
