#include "reflo/sim/ray_caster.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace reflo::sim {
namespace {

constexpr int kBins = 720;  // 0.5 deg of map-frame direction per bin

double Cross(const Eigen::Vector2d& p, const Eigen::Vector2d& q) { return p.x() * q.y() - p.y() * q.x(); }

double DistanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d e = b - a;
  const double len2 = e.squaredNorm();
  const double u = len2 > 0.0 ? std::clamp((p - a).dot(e) / len2, 0.0, 1.0) : 0.0;
  return (a + u * e - p).norm();
}

double RangeLaw(double ref_range, double range, double exponent) {
  return std::pow(ref_range / std::max(range, 0.05), exponent);
}

}  // namespace

double RayCircle(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir, const Eigen::Vector2d& center,
                 double radius) {
  const Eigen::Vector2d m = origin - center;
  const double b = m.dot(dir);
  const double c = m.squaredNorm() - radius * radius;
  if (c > 0.0 && b > 0.0) return -1.0;  // outside and pointing away
  const double disc = b * b - c;
  if (disc < 0.0) return -1.0;
  const double t = -b - std::sqrt(disc);
  return t >= 0.0 ? t : -1.0;  // an origin inside the circle sees nothing of it
}

double RaySegment(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir, const Eigen::Vector2d& a,
                  const Eigen::Vector2d& b) {
  const Eigen::Vector2d e = b - a;
  const double denom = Cross(dir, e);
  if (std::abs(denom) < 1e-15) return -1.0;  // parallel: a grazing ray returns nothing
  const Eigen::Vector2d ao = a - origin;
  const double t = Cross(ao, e) / denom;
  const double u = Cross(ao, dir) / denom;
  if (t < 0.0 || u < 0.0 || u > 1.0) return -1.0;
  return t;
}

double HitIntensity(const ScannerModel& model, const World& world, const RayHit& hit) {
  const double c = std::clamp(hit.cos_incidence, 0.0, 1.0);
  double i = 0.0;
  auto diffuse = [&](double reflectivity) {
    return std::min(model.diffuse_i_cap, model.diffuse_i0 * reflectivity * c *
                                             RangeLaw(model.diffuse_ref_range, hit.range,
                                                      model.diffuse_range_exponent));
  };
  switch (hit.kind) {
    case HitKind::kNone:
      return 0.0;
    case HitKind::kReflector:
      i = model.reflector_i0 * std::pow(c, model.reflector_cos_exponent) *
          RangeLaw(model.reflector_ref_range, hit.range, model.reflector_range_exponent);
      break;
    case HitKind::kWall:
      i = diffuse(world.walls[hit.index].reflectivity);
      break;
    case HitKind::kPillar:
      i = diffuse(world.pillars[hit.index].reflectivity);
      break;
    case HitKind::kSpurious: {
      const Segment& s = world.spurious[hit.index];
      if (s.kind == SurfaceKind::kRetroStrip) {
        i = model.strip_i0 * std::pow(c, model.strip_cos_exponent) *
            RangeLaw(model.reflector_ref_range, hit.range, model.reflector_range_exponent);
      } else if (s.kind == SurfaceKind::kShinyMetal) {
        const double incidence = std::acos(c);
        const double lobe = incidence / model.metal_lobe;
        i = diffuse(s.reflectivity) + model.metal_i0 * std::exp(-lobe * lobe) *
                                          RangeLaw(model.reflector_ref_range, hit.range,
                                                   model.reflector_range_exponent);
      } else {
        i = diffuse(s.reflectivity);
      }
      break;
    }
  }
  return std::clamp(i, model.intensity_min, model.intensity_max);
}

RayCaster::RayCaster(const World* world, const ScannerModel* model)
    : world_(world), model_(model), bins_(kBins) {}

int RayCaster::BinOf(const Eigen::Vector2d& dir) const {
  const double a = std::atan2(dir.y(), dir.x());  // [-pi, pi]
  int b = static_cast<int>((a + kPi) * (kBins / (2.0 * kPi)));
  return b >= kBins ? b - kBins : (b < 0 ? 0 : b);
}

void RayCaster::AddToBins(int kind, int index, double angle_center, double half_width) {
  auto push = [&](int b) {
    Bin& bin = bins_[b];
    switch (kind) {
      case 0: bin.reflectors.push_back(index); break;
      case 1: bin.walls.push_back(index); break;
      case 2: bin.pillars.push_back(index); break;
      default: bin.spurious.push_back(index); break;
    }
  };
  if (half_width >= kPi) {
    for (int b = 0; b < kBins; ++b) push(b);
    return;
  }
  // One spare bin on each side absorbs rounding at the bin edges.
  const double per_bin = kBins / (2.0 * kPi);
  const int first = static_cast<int>(std::floor((angle_center - half_width + kPi) * per_bin)) - 1;
  const int last = static_cast<int>(std::floor((angle_center + half_width + kPi) * per_bin)) + 1;
  const int n = std::min(kBins, last - first + 1);
  for (int k = 0; k < n; ++k) push(((first + k) % kBins + kBins) % kBins);
}

void RayCaster::PrepareAll() {
  for (Bin& b : bins_) {
    b.reflectors.clear();
    b.walls.clear();
    b.pillars.clear();
    b.spurious.clear();
  }
  for (size_t i = 0; i < world_->reflectors.size(); ++i) AddToBins(0, static_cast<int>(i), 0.0, kPi);
  for (size_t i = 0; i < world_->walls.size(); ++i) AddToBins(1, static_cast<int>(i), 0.0, kPi);
  for (size_t i = 0; i < world_->pillars.size(); ++i) AddToBins(2, static_cast<int>(i), 0.0, kPi);
  for (size_t i = 0; i < world_->spurious.size(); ++i) AddToBins(3, static_cast<int>(i), 0.0, kPi);
}

void RayCaster::Prepare(const Eigen::Vector2d& center, double sweep_radius) {
  for (Bin& b : bins_) {
    b.reflectors.clear();
    b.walls.clear();
    b.pillars.clear();
    b.spurious.clear();
  }
  const double reach = model_->max_range + sweep_radius;
  // A ray from any point within sweep_radius of `center` towards a circle lies
  // within asin((r + sweep) / d) of the direction from `center` to its centre.
  // A reflector's mixed-pixel halo reaches this much farther in angle (0 without one).
  const double halo = 0.5 * model_->mixed_pixel_footprint_beams * std::abs(model_->angle_increment());
  auto add_circle = [&](int kind, int index, const Eigen::Vector2d& c, double r) {
    const Eigen::Vector2d d = c - center;
    const double dist = d.norm();
    if (dist - r > reach) return;
    const double s = (r + sweep_radius) / std::max(dist, 1e-12);
    const double extra = kind == 0 ? halo : 0.0;
    AddToBins(kind, index, std::atan2(d.y(), d.x()), s >= 1.0 ? kPi : std::asin(s) + 1e-6 + extra);
  };
  // A segment's directions seen from `center` span the arc between its end
  // points; a ray from within sweep_radius differs by at most asin(sweep / d_min).
  auto add_segment = [&](int kind, int index, const Segment& seg) {
    const double d_min = DistanceToSegment(center, seg.a, seg.b);
    if (d_min > reach) return;
    if (d_min <= sweep_radius * 1.0001 + 1e-9) {
      AddToBins(kind, index, 0.0, kPi);
      return;
    }
    const Eigen::Vector2d da = seg.a - center, db = seg.b - center;
    const double aa = std::atan2(da.y(), da.x());
    const double diff = NormalizeAngle(std::atan2(db.y(), db.x()) - aa);
    AddToBins(kind, index, aa + 0.5 * diff, 0.5 * std::abs(diff) + std::asin(sweep_radius / d_min) + 1e-6);
  };
  for (size_t i = 0; i < world_->reflectors.size(); ++i) {
    add_circle(0, static_cast<int>(i), world_->reflectors[i].position, world_->reflectors[i].radius);
  }
  for (size_t i = 0; i < world_->walls.size(); ++i) add_segment(1, static_cast<int>(i), world_->walls[i]);
  for (size_t i = 0; i < world_->pillars.size(); ++i) {
    add_circle(2, static_cast<int>(i), world_->pillars[i].center, world_->pillars[i].radius);
  }
  for (size_t i = 0; i < world_->spurious.size(); ++i) add_segment(3, static_cast<int>(i), world_->spurious[i]);
}

const std::vector<int>& RayCaster::ReflectorCandidates(const Eigen::Vector2d& dir) const {
  return bins_[BinOf(dir)].reflectors;
}

RayHit RayCaster::Cast(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir, int skip_reflector) const {
  const Bin& bin = bins_[BinOf(dir)];
  RayHit best;
  double best_t = std::numeric_limits<double>::infinity();
  for (int i : bin.reflectors) {
    if (i == skip_reflector) continue;
    const Reflector& r = world_->reflectors[i];
    const double t = RayCircle(origin, dir, r.position, r.radius);
    if (t >= 0.0 && t < best_t) {
      best_t = t;
      best.kind = HitKind::kReflector;
      best.index = i;
    }
  }
  for (int i : bin.pillars) {
    const Pillar& p = world_->pillars[i];
    const double t = RayCircle(origin, dir, p.center, p.radius);
    if (t >= 0.0 && t < best_t) {
      best_t = t;
      best.kind = HitKind::kPillar;
      best.index = i;
    }
  }
  for (int i : bin.walls) {
    const Segment& s = world_->walls[i];
    const double t = RaySegment(origin, dir, s.a, s.b);
    if (t >= 0.0 && t < best_t) {
      best_t = t;
      best.kind = HitKind::kWall;
      best.index = i;
    }
  }
  for (int i : bin.spurious) {
    const Segment& s = world_->spurious[i];
    const double t = RaySegment(origin, dir, s.a, s.b);
    if (t >= 0.0 && t < best_t) {
      best_t = t;
      best.kind = HitKind::kSpurious;
      best.index = i;
    }
  }
  if (best.kind == HitKind::kNone) return best;
  best.range = best_t;
  const Eigen::Vector2d hit = origin + best_t * dir;
  Eigen::Vector2d normal;
  switch (best.kind) {
    case HitKind::kReflector:
      normal = (hit - world_->reflectors[best.index].position).normalized();
      break;
    case HitKind::kPillar:
      normal = (hit - world_->pillars[best.index].center).normalized();
      break;
    default: {
      const Segment& s = best.kind == HitKind::kWall ? world_->walls[best.index] : world_->spurious[best.index];
      const Eigen::Vector2d e = (s.b - s.a).normalized();
      normal = Eigen::Vector2d(-e.y(), e.x());
      break;
    }
  }
  best.cos_incidence = std::min(1.0, std::abs(normal.dot(dir)));
  best.intensity = HitIntensity(*model_, *world_, best);
  return best;
}

}  // namespace reflo::sim
