#include "scenario_util.h"

#include <cmath>
#include <cstdio>

namespace reflo::sim::internal {

void SceneBuilder::AddReflector(int id, double x, double y, bool init, Placement p) {
  Reflector r;
  r.id = id;
  r.position = Eigen::Vector2d(x, y);
  r.radius = s_->map.reflector_radius;
  r.init = init;
  if (p != Placement::kMapOnly) s_->world.reflectors.push_back(r);
  if (p != Placement::kWorldOnly) s_->map.reflectors.push_back(r);
}

void SceneBuilder::AddWall(double ax, double ay, double bx, double by, double reflectivity) {
  Segment seg;
  seg.a = Eigen::Vector2d(ax, ay);
  seg.b = Eigen::Vector2d(bx, by);
  seg.reflectivity = reflectivity;
  s_->world.walls.push_back(seg);
}

void SceneBuilder::AddPolygon(const std::vector<double>& xy, double reflectivity) {
  const size_t n = xy.size() / 2;
  for (size_t i = 0; i < n; ++i) {
    const size_t j = (i + 1) % n;
    AddWall(xy[2 * i], xy[2 * i + 1], xy[2 * j], xy[2 * j + 1], reflectivity);
  }
}

void SceneBuilder::AddBox(double x0, double y0, double x1, double y1, double reflectivity) {
  AddPolygon({x0, y0, x1, y0, x1, y1, x0, y1}, reflectivity);
}

void SceneBuilder::AddPillar(double x, double y, double radius, double reflectivity) {
  Pillar p;
  p.center = Eigen::Vector2d(x, y);
  p.radius = radius;
  p.reflectivity = reflectivity;
  s_->world.pillars.push_back(p);
}

void SceneBuilder::AddSpurious(SurfaceKind kind, double ax, double ay, double bx, double by) {
  Segment seg;
  seg.a = Eigen::Vector2d(ax, ay);
  seg.b = Eigen::Vector2d(bx, by);
  seg.kind = kind;
  seg.reflectivity = 0.6;
  s_->world.spurious.push_back(seg);
}

void SceneBuilder::MakeInitMapFromFlags() {
  ReflectorMap init;
  init.frame = s_->map.frame;
  init.reflector_radius = s_->map.reflector_radius;
  for (const Reflector& r : s_->map.reflectors) {
    if (r.init) init.reflectors.push_back(r);
  }
  s_->init_map = init;
}

void SceneBuilder::Param(const std::string& key, double value) { Param(key, FormatNumber(value)); }

void SceneBuilder::Param(const std::string& key, const std::string& value) {
  for (auto& kv : s_->parameters) {
    if (kv.first == key) {
      kv.second = value;
      return;
    }
  }
  s_->parameters.emplace_back(key, value);
}

void DisplaceWorldReflectors(Scenario* s, const std::vector<int>& ids, double distance, Rng* rng) {
  for (Reflector& r : s->world.reflectors) {
    for (int id : ids) {
      if (r.id != id) continue;
      const double a = rng->Uniform(-kPi, kPi);
      r.position += distance * Eigen::Vector2d(std::cos(a), std::sin(a));
    }
  }
}

Scenario BaseScenario(const std::string& name, const ScenarioParams& params) {
  Scenario s;
  s.name = name;
  s.seed = params.seed;
  s.true_mount.T_vehicle_lidar = Pose2(0.30, 0.0, 0.0);
  s.nominal_mount = s.true_mount;
  s.parameters.emplace_back("seed", std::to_string(params.seed));
  return s;
}

void ApplyDuration(Scenario* s, const ScenarioParams& params) {
  if (params.duration_s > 0.0) {
    s->end_time = std::min(s->trajectory->end_time(), s->trajectory->start_time() + params.duration_s);
  } else {
    s->end_time = s->trajectory->end_time();
  }
  SceneBuilder(s).Param("duration_s", s->end_time - s->trajectory->start_time());
}

StatusOr<Scenario> Finish(Scenario s, const TrajectoryBuilder& b, const ScenarioParams& params) {
  auto traj = b.Build();
  if (!traj.ok()) return Status::Internal("scenario " + s.name + ": " + traj.status().message());
  s.trajectory = *traj;
  ApplyDuration(&s, params);
  return s;
}

void FlagInitNear(Scenario* s, const Eigen::Vector2d& p, double radius) {
  for (Reflector& r : s->map.reflectors) r.init = (r.position - p).norm() <= radius;
  for (Reflector& r : s->world.reflectors) r.init = (r.position - p).norm() <= radius;
  SceneBuilder(s).MakeInitMapFromFlags();
}

void UseRealisticScanner(ScannerModel* m) {
  // Dropped fraction 0.008 * (0.75 * 1 + 0.25 * 2.5) = 1.1 % of revolutions.
  m->drop_probability = 0.008;
  m->drop_burst_probability = 0.25;
  m->drop_burst_max = 3;
  m->rate_error = 3e-4;
  // 5 beam spacings: 2-3 blended beams at each edge (scanner_realism_test.cc).
  m->mixed_pixel_footprint_beams = 5.0;
  m->mixed_pixel_halo_energy = 0.2;
}

std::string FormatNumber(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.9g", v);
  return buf;
}

}  // namespace reflo::sim::internal
