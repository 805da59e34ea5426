#include "reflo/sim/scan_simulator.h"

#include <algorithm>
#include <cmath>
#include <unordered_set>

namespace reflo::sim {
namespace {

double Cross(const Eigen::Vector2d& p, const Eigen::Vector2d& q) { return p.x() * q.y() - p.y() * q.x(); }

double EffectiveEnd(const Scenario& s) {
  const double end = s.trajectory->end_time();
  return s.end_time > 0.0 ? std::min(s.end_time, end) : end;
}

}  // namespace

int ScanCount(const Scenario& scenario) {
  if (!scenario.trajectory) return 0;
  const ScannerModel& m = scenario.scanner;
  const double span = (m.beams - 1) * m.time_increment();
  const double avail = EffectiveEnd(scenario) - scenario.trajectory->start_time() - span;
  if (avail < -1e-9) return 0;
  return static_cast<int>(std::floor(avail / m.period() + 1e-9)) + 1;
}

ScanSimulator::ScanSimulator(const Scenario& scenario, uint64_t seed)
    : scenario_(scenario), caster_(&scenario.world, &scenario.scanner), rng_(StreamSeed(seed, 1)) {
  std::unordered_set<int> ids;
  for (const Reflector& r : scenario.map.reflectors) ids.insert(r.id);
  mapped_.resize(scenario.world.reflectors.size());
  for (size_t i = 0; i < mapped_.size(); ++i) mapped_[i] = ids.count(scenario.world.reflectors[i].id) ? 1 : 0;
  hits_.assign(scenario.world.reflectors.size(), 0);
  count_ = ScanCount(scenario);
}

void ScanSimulator::CastBeam(const Pose2& T_map_lidar, double beam_angle, double* range, double* intensity) {
  const ScannerModel& m = scenario_.scanner;
  const World& world = scenario_.world;
  const Eigen::Vector2d o = T_map_lidar.translation();
  const double phi = T_map_lidar.theta + beam_angle;
  const Eigen::Vector2d d(std::cos(phi), std::sin(phi));
  const RayHit h = caster_.Cast(o, d);
  if (h.kind == HitKind::kReflector) ++hits_[h.index];

  double r_out = h.kind == HitKind::kNone ? 0.0 : h.range;
  double i_out = h.intensity;
  if (m.mixed_pixels == MixedPixels::kOn) {
    // The beam footprint (width exit + range * divergence) straddles a
    // cylinder's edge: the return blends the cylinder and what lies behind it,
    // weighted by the energy each part returns (time-of-flight of the summed pulse).
    int edge = -1;
    double edge_range = 0.0, edge_perp = 0.0, edge_hw = 0.0;
    for (int j : caster_.ReflectorCandidates(d)) {
      const Reflector& ref = world.reflectors[j];
      const Eigen::Vector2d c = ref.position - o;
      const double along = c.dot(d);
      if (along <= 0.0) continue;
      const double perp = std::abs(Cross(d, c));
      const double hw = 0.5 * (m.beam_exit_width + along * m.beam_divergence);
      if (perp >= ref.radius + hw || perp <= ref.radius - hw) continue;
      const double fg = along - std::sqrt(std::max(0.0, ref.radius * ref.radius - perp * perp));
      const bool central_is_j = h.kind == HitKind::kReflector && h.index == j;
      if (!central_is_j && h.kind != HitKind::kNone && h.range < fg) continue;  // occluded
      if (edge < 0 || fg < edge_range) {
        edge = j;
        edge_range = fg;
        edge_perp = perp;
        edge_hw = hw;
      }
    }
    if (edge >= 0) {
      const Reflector& ref = world.reflectors[edge];
      const double f = std::clamp((ref.radius + edge_hw - edge_perp) / (2.0 * edge_hw), 0.0, 1.0);
      const double lo = std::max(edge_perp - edge_hw, -ref.radius);
      const double hi = std::min(edge_perp + edge_hw, ref.radius);
      const double pm = 0.5 * (lo + hi) / ref.radius;
      RayHit fg_hit;
      fg_hit.kind = HitKind::kReflector;
      fg_hit.index = edge;
      fg_hit.range = edge_range;
      fg_hit.cos_incidence = std::sqrt(std::max(0.0, 1.0 - pm * pm));
      const double e_fg = f * HitIntensity(m, world, fg_hit);
      const RayHit bg = (h.kind == HitKind::kReflector && h.index == edge) ? caster_.Cast(o, d, edge) : h;
      const bool bg_valid = bg.kind != HitKind::kNone && bg.range <= m.max_range;
      const double e_bg = bg_valid ? (1.0 - f) * bg.intensity : 0.0;
      if (e_fg + e_bg > 0.0) {
        r_out = (e_fg * edge_range + (bg_valid ? e_bg * bg.range : 0.0)) / (e_fg + e_bg);
        i_out = e_fg + e_bg;
      }
    }
  }
  if (r_out <= 0.0) {
    *range = 0.0;
    *intensity = 0.0;
    return;
  }
  if (m.range_sigma > 0.0) r_out += rng_.Normal(m.range_sigma);
  if (m.intensity_rel_sigma > 0.0) i_out *= 1.0 + rng_.Normal(m.intensity_rel_sigma);
  if (r_out > m.max_range || r_out < m.min_range) {
    *range = 0.0;
    *intensity = 0.0;
    return;
  }
  *range = r_out;
  *intensity = std::clamp(std::round(i_out), m.intensity_min, m.intensity_max);
}

bool ScanSimulator::Next(Scan* scan, PoseRecord* truth) {
  if (index_ >= count_) return false;
  const ScannerModel& m = scenario_.scanner;
  const Trajectory& traj = *scenario_.trajectory;
  const Pose2& T_vehicle_lidar = scenario_.true_mount.T_vehicle_lidar;
  const int n = m.beams;
  const double ti = m.time_increment();
  const double t0 = traj.start_time() + index_ * m.period();
  const double t_last = t0 + (n - 1) * ti;

  // Cull once per revolution around the LiDAR's path during the scan.
  constexpr int kSamples = 9;
  Eigen::Vector2d samples[kSamples];
  for (int s = 0; s < kSamples; ++s) {
    samples[s] = (traj.PoseAt(t0 + (t_last - t0) * s / (kSamples - 1)) * T_vehicle_lidar).translation();
  }
  const Eigen::Vector2d center = samples[kSamples / 2];
  double sweep = 0.0;
  for (const Eigen::Vector2d& p : samples) sweep = std::max(sweep, (p - center).norm());
  // Margin: the path between samples bows out by far less than 1 cm at
  // vehicle speeds (sagitta of a 1/8 scan chord).
  caster_.Prepare(center, sweep + 0.01);

  std::fill(hits_.begin(), hits_.end(), 0);
  scan->stamp = scenario_.start_stamp + t0;
  scan->angle_min = m.angle_min;
  scan->angle_increment = m.angle_increment();
  scan->time_increment = ti;
  scan->ranges.resize(n);
  scan->intensities.resize(n);
  for (int k = 0; k < n; ++k) {
    const Pose2 T_map_lidar = traj.PoseAt(t0 + k * ti) * T_vehicle_lidar;
    CastBeam(T_map_lidar, scan->BeamAngle(k), &scan->ranges[k], &scan->intensities[k]);
  }

  visible_.clear();
  int matched = 0;
  for (size_t i = 0; i < hits_.size(); ++i) {
    if (hits_[i] > 0) {
      visible_.push_back(static_cast<int>(i));
      matched += mapped_[i];
    }
  }
  truth->stamp = scan->EndTime();
  truth->T_map_vehicle = traj.PoseAt(t_last);
  truth->status = NavStatus::kExcellent;
  truth->rms = 0.0;
  truth->matched = matched;
  truth->extra.clear();
  ++index_;
  return true;
}

std::vector<OdomSample> SimulateOdometry(const Scenario& scenario, double rate_hz, uint64_t seed) {
  std::vector<OdomSample> out;
  if (!scenario.trajectory) return out;
  const OdometryNoise& noise = scenario.odometry;
  const double rate = rate_hz > 0.0 ? rate_hz : noise.rate_hz;
  if (!(rate > 0.0)) return out;
  Rng rng(StreamSeed(seed, 2));
  const double start = scenario.trajectory->start_time();
  const double end = EffectiveEnd(scenario);
  const long count = static_cast<long>(std::floor((end - start) * rate + 1e-9)) + 1;
  out.reserve(count);
  for (long j = 0; j < count; ++j) {
    const double t = start + j / rate;
    const Eigen::Vector3d v = scenario.trajectory->BodyVelocityAt(t);
    OdomSample s;
    s.stamp = scenario.start_stamp + t;
    // Encoders read exactly zero at standstill; noise only while moving.
    const bool moving = std::abs(v.x()) > 1e-6 || std::abs(v.z()) > 1e-6;
    s.v = (1.0 + noise.v_scale_error) * v.x() + (moving ? rng.Normal(noise.v_sigma) : 0.0);
    s.omega = (1.0 + noise.omega_scale_error) * v.z() +
              (moving ? noise.omega_bias + rng.Normal(noise.omega_sigma) : 0.0);
    out.push_back(s);
  }
  return out;
}

}  // namespace reflo::sim
