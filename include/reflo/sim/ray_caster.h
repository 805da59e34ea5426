// Exact 2D ray casting against a World: cylinders (to the surface), segments,
// pillars; the nearest hit wins (occlusion). Intensities follow ScannerModel.
#ifndef REFLO_SIM_RAY_CASTER_H_
#define REFLO_SIM_RAY_CASTER_H_

#include <vector>

#include <Eigen/Core>

#include "reflo/sim/scanner_model.h"
#include "reflo/sim/world.h"

namespace reflo::sim {

enum class HitKind { kNone, kReflector, kWall, kPillar, kSpurious };

struct RayHit {
  HitKind kind = HitKind::kNone;
  int index = -1;        // index into the World's vector of that kind
  double range = 0.0;    // m, along the ray (0 when kind == kNone)
  double cos_incidence = 0.0;  // between the ray and the surface normal
  double intensity = 0.0;      // noise-free, scanner units (before mixing)
};

// Noise-free, purely geometric intensity of a hit (ScannerModel's laws).
double HitIntensity(const ScannerModel& model, const World& world, const RayHit& hit);

// Distance along the ray from `origin` in unit direction `dir` to the circle
// (center, radius), or a negative number when it misses or lies behind.
double RayCircle(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir, const Eigen::Vector2d& center,
                 double radius);
// Same for the segment a-b.
double RaySegment(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir, const Eigen::Vector2d& a,
                  const Eigen::Vector2d& b);

// Ray caster over a World with a per-revolution cull: Prepare() keeps the
// objects that a ray from anywhere within `sweep_radius` of `center` and
// shorter than max_range can reach, binned by map-frame direction.
class RayCaster {
 public:
  RayCaster(const World* world, const ScannerModel* model);  // both must outlive the caster
  // Culls for rays starting within sweep_radius (m) of center (map frame).
  void Prepare(const Eigen::Vector2d& center, double sweep_radius);
  // Prepares for every object (no cull); Cast then tests everything.
  void PrepareAll();
  // Nearest hit along the ray; `skip_reflector` (index) is ignored (for mixed pixels).
  RayHit Cast(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir, int skip_reflector = -1) const;
  // Reflector candidates of the bin of direction dir (for the mixed-pixel test).
  const std::vector<int>& ReflectorCandidates(const Eigen::Vector2d& dir) const;

 private:
  struct Bin {
    std::vector<int> reflectors, walls, pillars, spurious;
  };
  int BinOf(const Eigen::Vector2d& dir) const;
  void AddToBins(int kind, int index, double angle_center, double half_width);
  const World* world_;
  const ScannerModel* model_;
  std::vector<Bin> bins_;
};

}  // namespace reflo::sim

#endif  // REFLO_SIM_RAY_CASTER_H_
