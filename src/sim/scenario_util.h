// Helpers for building scenarios: places reflectors in the world and/or the
// map, adds walls and boxes, and records the parameters used.
#ifndef REFLO_SRC_SIM_SCENARIO_UTIL_H_
#define REFLO_SRC_SIM_SCENARIO_UTIL_H_

#include <string>
#include <vector>

#include "reflo/sim/rng.h"
#include "reflo/sim/scenario.h"

namespace reflo::sim::internal {

enum class Placement { kWorldAndMap, kWorldOnly, kMapOnly };

class SceneBuilder {
 public:
  explicit SceneBuilder(Scenario* s) : s_(s) {}
  // A reflector of the default radius (0.040 m) at (x, y).
  void AddReflector(int id, double x, double y, bool init = false, Placement p = Placement::kWorldAndMap);
  void AddWall(double ax, double ay, double bx, double by, double reflectivity = 0.5);
  // Closed polygon of walls through the points (x0, y0, x1, y1, ...).
  void AddPolygon(const std::vector<double>& xy, double reflectivity = 0.5);
  // Axis-aligned box (racks, cabinets) from (x0, y0) to (x1, y1).
  void AddBox(double x0, double y0, double x1, double y1, double reflectivity = 0.5);
  void AddPillar(double x, double y, double radius, double reflectivity = 0.5);
  void AddSpurious(SurfaceKind kind, double ax, double ay, double bx, double by);
  // The init-flagged map reflectors as a separate init map (init_map.yaml).
  void MakeInitMapFromFlags();
  void Param(const std::string& key, double value);
  void Param(const std::string& key, const std::string& value);

 private:
  Scenario* s_;
};

// Moves every world reflector whose id is in `ids` by exactly `distance` m in
// a random direction (seeded). The map keeps the nominal positions.
void DisplaceWorldReflectors(Scenario* s, const std::vector<int>& ids, double distance, Rng* rng);

// Common defaults: scanner, odometry noise, LiDAR 0.30 m ahead of the vehicle
// origin (true = nominal), start stamp.
Scenario BaseScenario(const std::string& name, const ScenarioParams& params);

// Clips the run to params.duration_s when given (moving scenarios).
void ApplyDuration(Scenario* s, const ScenarioParams& params);

// Builds the trajectory into `s` and applies the duration.
StatusOr<Scenario> Finish(Scenario s, const TrajectoryBuilder& b, const ScenarioParams& params);

// Flags the reflectors (map and world) within `radius` m of `p` as init and
// makes the init map of them.
void FlagInitNear(Scenario* s, const Eigen::Vector2d& p, double radius);

// The scanner of the issue-10 scenarios, as hard as a real R2000 on a vehicle:
// about 1 % of revolutions dropped (a quarter of the drops bursts of 2-3), a
// spin rate 3e-4 off the reported one, reflector edges blooming over 2-3 beams.
void UseRealisticScanner(ScannerModel* m);

std::string FormatNumber(double v);

}  // namespace reflo::sim::internal

#endif  // REFLO_SRC_SIM_SCENARIO_UTIL_H_
