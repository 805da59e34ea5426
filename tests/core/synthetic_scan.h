// Exact synthetic scans for the localizer's unit tests: a LiDAR moving with a
// constant vehicle-frame twist, cylinders of a known radius, a background
// circle of low intensity, optional Gaussian range noise. Every beam is cast
// from the LiDAR pose at its own time.
#ifndef REFLO_TESTS_CORE_SYNTHETIC_SCAN_H_
#define REFLO_TESTS_CORE_SYNTHETIC_SCAN_H_

#include <cmath>
#include <random>
#include <vector>

#include "reflo/core/motion_model.h"
#include "reflo/core/types.h"

namespace reflo::testing {

struct SyntheticScanner {
  int beams = 1440;
  double period = 0.05;          // s
  double background = 25.0;      // m, radius of the background circle around the LiDAR
  double reflector_intensity = 3000.0;
  double background_intensity = 200.0;
  double range_sigma = 0.0;      // m
  Pose2 T_vehicle_lidar;
  unsigned seed = 1;
};

// One revolution starting at `stamp` with the vehicle at T_map_vehicle_start
// and moving with `twist` (vx, vy, omega in the vehicle frame).
inline Scan MakeScan(const SyntheticScanner& s, const ReflectorMap& map, const Pose2& T_map_vehicle_start,
                     const Eigen::Vector3d& twist, double stamp, std::mt19937* rng = nullptr) {
  Scan scan;
  scan.stamp = stamp;
  scan.angle_increment = 2.0 * kPi / s.beams;
  scan.angle_min = -kPi;
  scan.time_increment = s.period / s.beams;
  scan.ranges.resize(s.beams);
  scan.intensities.resize(s.beams);
  std::normal_distribution<double> noise(0.0, s.range_sigma > 0 ? s.range_sigma : 1.0);
  for (int k = 0; k < s.beams; ++k) {
    const double dt = k * scan.time_increment;
    const Pose2 T_map_lidar = T_map_vehicle_start * ExpSE2(twist, dt) * s.T_vehicle_lidar;
    const double a = T_map_lidar.theta + scan.BeamAngle(k);
    const Eigen::Vector2d o = T_map_lidar.translation(), d(std::cos(a), std::sin(a));
    double best = s.background;
    double intensity = s.background_intensity;
    for (const Reflector& r : map.reflectors) {
      const Eigen::Vector2d oc = o - r.position;
      const double b = oc.dot(d), c = oc.squaredNorm() - r.radius * r.radius;
      const double disc = b * b - c;
      if (disc < 0) continue;
      const double t = -b - std::sqrt(disc);
      if (t > 0 && t < best) {
        best = t;
        intensity = s.reflector_intensity;
      }
    }
    if (rng && s.range_sigma > 0) best += noise(*rng);
    scan.ranges[k] = best;
    scan.intensities[k] = intensity;
  }
  return scan;
}

inline ReflectorMap MakeMap(const std::vector<Eigen::Vector2d>& points, double radius = 0.04) {
  ReflectorMap map;
  map.reflector_radius = radius;
  int id = 1;
  for (const auto& p : points) {
    Reflector r;
    r.id = id++;
    r.position = p;
    r.radius = radius;
    map.reflectors.push_back(r);
  }
  return map;
}

// A 20 x 10 m hall with 12 irregularly placed reflectors (no repeated pair lengths).
inline ReflectorMap HallMap() {
  return MakeMap({{0.3, 0.4},   {4.1, -0.2},  {8.7, 0.6},  {13.2, -0.5}, {17.9, 0.3}, {19.6, 4.4},
                  {16.1, 9.2},  {11.4, 10.3}, {6.2, 9.6},  {1.1, 10.1},  {-0.6, 5.3}, {9.8, 5.7}});
}

}  // namespace reflo::testing

#endif  // REFLO_TESTS_CORE_SYNTHETIC_SCAN_H_
