// The simulated world: what the LiDAR really sees (true reflector centres and
// radii, walls, racks, pillars and spurious bright objects).
#ifndef REFLO_SIM_WORLD_H_
#define REFLO_SIM_WORLD_H_

#include <vector>

#include <Eigen/Core>

#include "reflo/core/types.h"

namespace reflo::sim {

// How a surface returns light (see scanner_model.h for the intensity laws).
enum class SurfaceKind {
  kDiffuse,      // walls, racks, pillars: dim, Lambertian
  kRetroStrip,   // flat retro-reflective tape (safety vest): bright at most incidences
  kShinyMetal,   // polished metal: bright only near normal incidence
};

struct Segment {
  Eigen::Vector2d a = Eigen::Vector2d::Zero();  // m, map frame
  Eigen::Vector2d b = Eigen::Vector2d::Zero();  // m, map frame
  double reflectivity = 0.5;                    // 0..1, scales the diffuse intensity
  SurfaceKind kind = SurfaceKind::kDiffuse;
};

// A solid circular column (not retro-reflective).
struct Pillar {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  // m, map frame
  double radius = 0.2;                               // m
  double reflectivity = 0.5;                         // 0..1
};

struct World {
  // TRUE cylinder centres and radii; ids match the map where the reflector is
  // mapped (extra, unmapped reflectors have ids absent from the map).
  std::vector<Reflector> reflectors;
  std::vector<Segment> walls;     // walls and racks (diffuse)
  std::vector<Pillar> pillars;
  std::vector<Segment> spurious;  // bright non-reflector objects (kRetroStrip, kShinyMetal)
};

// The reflectors of `world` as a map (true positions), init flags taken from
// `reference` by id.
ReflectorMap TrueMap(const World& world, const ReflectorMap& reference);

}  // namespace reflo::sim

#endif  // REFLO_SIM_WORLD_H_
