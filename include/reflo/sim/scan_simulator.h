// Streams simulated scans of a Scenario in time order, each beam cast from
// the LiDAR pose at its own time: T_map_lidar(t) = T_map_vehicle(t) * T_vehicle_lidar.
#ifndef REFLO_SIM_SCAN_SIMULATOR_H_
#define REFLO_SIM_SCAN_SIMULATOR_H_

#include <cstdint>
#include <vector>

#include "reflo/core/types.h"
#include "reflo/sim/ray_caster.h"
#include "reflo/sim/rng.h"
#include "reflo/sim/scenario.h"

namespace reflo::sim {

class ScanSimulator {
 public:
  // The scenario must outlive the simulator.
  ScanSimulator(const Scenario& scenario, uint64_t seed);
  // Fills the next revolution and its truth (the VEHICLE pose at the scan's
  // last-beam time, status kExcellent, rms 0, matched = mapped reflectors hit
  // by at least one beam). Returns false after the last complete revolution.
  bool Next(Scan* scan, PoseRecord* truth);
  // World reflector indices hit by at least one beam in the last scan.
  const std::vector<int>& visible_reflectors() const { return visible_; }
  int scans_done() const { return index_; }

 private:
  void CastBeam(const Pose2& T_map_lidar, double beam_angle, double* range, double* intensity);
  const Scenario& scenario_;
  RayCaster caster_;
  Rng rng_;
  std::vector<char> mapped_;   // per world reflector: its id is in the map
  std::vector<int> hits_;      // per world reflector: beams that hit it this scan
  std::vector<int> visible_;
  int index_ = 0;
  int count_ = 0;
};

// Wheel odometry samples (stamp on the scan-log clock) at scenario.odometry.rate_hz
// (rate_hz > 0 overrides it), with the scenario's noise and scale error.
std::vector<OdomSample> SimulateOdometry(const Scenario& scenario, double rate_hz, uint64_t seed);

}  // namespace reflo::sim

#endif  // REFLO_SIM_SCAN_SIMULATOR_H_
