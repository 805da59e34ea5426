// A small, exact ray caster for the extractor / centre tests and benchmarks:
// cylinders (bright, intensity falling with incidence), flat bright strips,
// and a dim circular background. Optional beam footprint (sub-rays) makes
// mixed pixels at silhouettes. Header-only, test code.
#ifndef REFLO_TESTS_CORE_CORE_A_SYNTHETIC_SCAN_H_
#define REFLO_TESTS_CORE_CORE_A_SYNTHETIC_SCAN_H_

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "reflo/core/types.h"

namespace reflo::testing {

struct Cylinder {
  Eigen::Vector2d centre;  // m, LiDAR frame
  double radius = 0.040;   // m
};

struct Strip {           // flat retro-reflective strip (e.g. a safety vest, tape on a rack)
  Eigen::Vector2d a, b;  // m, end points
};

struct SceneOptions {
  int beams = 1440;
  double angle_min = -kPi;  // rad
  bool clockwise = false;   // negative angle increment
  double rate_hz = 20.0;
  double background_range = 0.0;  // m, 0: no background returns
  double background_intensity = 300.0;
  double reflector_intensity = 3000.0;  // at normal incidence
  double incidence_exponent = 2.0;      // I = I0 cos(incidence)^k
  double saturation = 4095.0;
  double range_sigma = 0.0;      // m
  double intensity_sigma = 0.0;  // relative
  double beam_width = 0.0;       // rad, full footprint; 0: ideal ray
  int sub_rays = 5;              // across the footprint when beam_width > 0 (<= 16)
  double mixing_distance = 0.5;  // m, echoes closer than this merge into one
  double max_range = 30.0;       // m
};

struct Hit {
  double range = 0.0;  // 0: none
  double intensity = 0.0;
};

inline Hit CastRay(double angle, const std::vector<Cylinder>& cylinders, const std::vector<Strip>& strips,
                   const SceneOptions& o) {
  const Eigen::Vector2d u(std::cos(angle), std::sin(angle));
  Hit best;
  best.range = 1e300;
  for (const Cylinder& c : cylinders) {
    const double uc = u.dot(c.centre);
    const double disc = uc * uc - c.centre.squaredNorm() + c.radius * c.radius;
    if (disc < 0.0) continue;
    const double t = uc - std::sqrt(disc);
    if (t <= 0.0 || t >= best.range) continue;
    const Eigen::Vector2d n = (t * u - c.centre) / c.radius;
    const double cos_inc = std::max(0.0, -u.dot(n));
    best.range = t;
    best.intensity = o.reflector_intensity * std::pow(cos_inc, o.incidence_exponent);
  }
  for (const Strip& s : strips) {
    const Eigen::Vector2d d = s.b - s.a;
    const double den = u.x() * (-d.y()) - u.y() * (-d.x());
    if (std::abs(den) < 1e-12) continue;
    // t u = a + s d  ->  solve for t, s.
    const double t = (s.a.x() * (-d.y()) - s.a.y() * (-d.x())) / den;
    const double v = (u.x() * s.a.y() - u.y() * s.a.x()) / den;
    if (t <= 0.0 || v < 0.0 || v > 1.0 || t >= best.range) continue;
    const Eigen::Vector2d n = Eigen::Vector2d(-d.y(), d.x()).normalized();
    best.range = t;
    best.intensity =
        o.reflector_intensity * std::pow(std::abs(u.dot(n)), 0.5);  // retro-reflective: flat falloff
  }
  if (best.range > 1e299) {
    if (o.background_range > 0.0) return {o.background_range, o.background_intensity};
    return {};
  }
  return best;
}

// One revolution seen from the origin of the LiDAR frame.
inline Scan MakeScan(const std::vector<Cylinder>& cylinders, const std::vector<Strip>& strips,
                     const SceneOptions& o, std::mt19937* rng = nullptr, double stamp = 100.0) {
  Scan scan;
  scan.stamp = stamp;
  const double step = 2.0 * kPi / o.beams;
  scan.angle_increment = o.clockwise ? -step : step;
  scan.angle_min = o.angle_min;
  scan.time_increment = 1.0 / (o.rate_hz * o.beams);
  scan.ranges.resize(o.beams);
  scan.intensities.resize(o.beams);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int k = 0; k < o.beams; ++k) {
    const double a = scan.BeamAngle(k);
    Hit h;
    if (o.beam_width > 0.0 && o.sub_rays > 1) {
      // Footprint: the strongest sub-ray echo, merged with the sub-rays whose
      // range is within the pulse's mixing distance of it (a pulsed scanner
      // cannot separate echoes closer than that: a mixed pixel lies between
      // the surfaces, intensity-weighted, with reduced intensity).
      Hit sub[16];
      const int m = std::min(o.sub_rays, 16);
      int strongest = -1;
      for (int j = 0; j < m; ++j) {
        const double off = o.beam_width * ((j + 0.5) / m - 0.5);
        sub[j] = CastRay(a + off, cylinders, strips, o);
        if (sub[j].range > 0.0 && (strongest < 0 || sub[j].intensity > sub[strongest].intensity))
          strongest = j;
      }
      if (strongest >= 0) {
        double w_sum = 0.0, r_sum = 0.0;
        for (int j = 0; j < m; ++j) {
          if (sub[j].range <= 0.0 || std::abs(sub[j].range - sub[strongest].range) > o.mixing_distance)
            continue;
          w_sum += sub[j].intensity;
          r_sum += sub[j].intensity * sub[j].range;
        }
        if (w_sum > 0.0) h = {r_sum / w_sum, w_sum / m};
      }
    } else {
      h = CastRay(a, cylinders, strips, o);
    }
    if (h.range > o.max_range) h = {};
    if (h.range > 0.0 && rng != nullptr) {
      h.range += o.range_sigma * normal(*rng);
      h.intensity *= 1.0 + o.intensity_sigma * normal(*rng);
    }
    scan.ranges[k] = h.range;
    scan.intensities[k] = std::clamp(h.intensity, 0.0, o.saturation);
  }
  return scan;
}

inline Eigen::Vector2d AtPolar(double range, double bearing) {
  return {range * std::cos(bearing), range * std::sin(bearing)};
}

}  // namespace reflo::testing

#endif  // REFLO_TESTS_CORE_CORE_A_SYNTHETIC_SCAN_H_
