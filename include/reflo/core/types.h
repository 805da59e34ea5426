// The plain value types that travel between reflo's stages and adapters.
#ifndef REFLO_CORE_TYPES_H_
#define REFLO_CORE_TYPES_H_

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "reflo/core/fail_reason.h"
#include "reflo/core/pose2.h"

namespace reflo {

// One revolution of a 2D LiDAR (interfaces.md section 2). Beam k has angle
// angle_min + k*angle_increment and time stamp + k*time_increment.
struct Scan {
  double stamp = 0.0;            // s, time of the first beam
  double angle_min = 0.0;        // rad, sensor frame
  double angle_increment = 0.0;  // rad, negative for a clockwise scanner
  double time_increment = 0.0;   // s
  std::vector<double> ranges;       // m; 0, nan or inf = no return
  std::vector<double> intensities;  // scanner units (R2000: 32..4095)

  int size() const { return static_cast<int>(ranges.size()); }
  double BeamAngle(int k) const { return angle_min + k * angle_increment; }
  double BeamTime(int k) const { return stamp + k * time_increment; }
  // The time a pose computed from this scan refers to (interfaces.md section 6).
  double EndTime() const { return ranges.empty() ? stamp : BeamTime(size() - 1); }
  static bool IsReturn(double r) { return r > 0.0 && r < 1e30 && r == r; }
};

struct Reflector {
  int id = 0;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  // m, map frame, cylinder centre
  double radius = 0.040;                               // m
  bool init = false;  // part of the initialization set
};

struct ReflectorMap {
  std::string frame = "map";
  double reflector_radius = 0.040;  // m, default radius
  std::vector<Reflector> reflectors;
};

// LiDAR mounting calibration (interfaces.md section 5).
struct Mount {
  Pose2 T_vehicle_lidar;
  bool has_sigma = false;
  Eigen::Vector3d sigma = Eigen::Vector3d::Zero();  // x m, y m, yaw rad (1-sigma)
};

// SORLA CAN navigation status (interfaces.md section 6); the codes are fixed.
enum class NavStatus : uint8_t {
  kNotLocalized = 0,
  kExcellent = 1,
  kGood = 2,
  kNormal = 3,
  kMismatch = 4,
  kFailure = 5,
};

inline bool IsLocalized(NavStatus s) {
  return s == NavStatus::kExcellent || s == NavStatus::kGood || s == NavStatus::kNormal;
}

// One row of the pose CSV (interfaces.md section 6).
struct PoseRecord {
  double stamp = 0.0;          // s, last-beam time
  Pose2 T_map_vehicle;
  NavStatus status = NavStatus::kNotLocalized;
  double rms = 0.0;            // m
  int matched = 0;
  // Extra columns after `matched` (name, value), written in order.
  std::vector<std::pair<std::string, double>> extra;
  // Why the scan was not localized: the `reason` column, after the extras (kNone on status 1-3).
  FailReason reason = FailReason::kNone;
};

// One wheel-odometry sample (interfaces.md section 8).
struct OdomSample {
  double stamp = 0.0;  // s, scan-log clock
  double v = 0.0;      // m/s, forward speed of the vehicle reference point
  double omega = 0.0;  // rad/s
};

}  // namespace reflo

#endif  // REFLO_CORE_TYPES_H_
