#include "reflo/core/centre_estimator.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "reflo/core/pose2.h"

namespace reflo {
namespace {

// Beams either side of the peak (or plateau) that shape the log-parabola.
constexpr int kGaussianHalfWindow = 2;
// Equal tops over at least this many beams are a saturated plateau.
constexpr int kMinSaturatedPlateau = 3;

bool UsableRange(double r) { return r > 0.0 && std::isfinite(r); }

Eigen::Vector2d Polar(double range, double angle) {
  return {range * std::cos(angle), range * std::sin(angle)};
}

// The unit vectors of the beams' angles. The beams of a cluster are evenly
// spaced, so one sincos for the first and one for the step give them all by
// rotation (a cluster's 2-3 sincos per beam were a sixth of a scan's step);
// uneven ones, or more than fit, each get their own.
constexpr int kMaxDirections = 512;
struct Directions {
  double c[kMaxDirections];
  double s[kMaxDirections];
  bool valid = false;
};

void BeamDirections(const BeamSample* beams, int count, Directions* d) {
  d->valid = count > 0 && count <= kMaxDirections;
  if (!d->valid) return;
  const double a0 = beams[0].angle;
  const double h = count > 1 ? (beams[count - 1].angle - a0) / (count - 1) : 0.0;
  bool even = std::isfinite(a0) && std::isfinite(h);
  for (int i = 1; even && i < count; ++i) even = std::abs(beams[i].angle - (a0 + i * h)) <= 1e-9;
  if (!even) {
    for (int i = 0; i < count; ++i) {
      d->c[i] = std::cos(beams[i].angle);
      d->s[i] = std::sin(beams[i].angle);
    }
    return;
  }
  const double ch = std::cos(h), sh = std::sin(h);
  double c = std::cos(a0), sn = std::sin(a0);
  for (int i = 0; i < count; ++i) {
    d->c[i] = c;
    d->s[i] = sn;
    const double next_c = c * ch - sn * sh;
    sn = sn * ch + c * sh;
    c = next_c;
  }
}

Eigen::Vector2d PolarAt(const BeamSample* beams, const Directions& d, int i) {
  if (!d.valid) return Polar(beams[i].range, beams[i].angle);
  return {beams[i].range * d.c[i], beams[i].range * d.s[i]};
}

bool CentroidBearing(const BeamSample* beams, int count, double* bearing) {
  double w_sum = 0.0, a_sum = 0.0;
  for (int i = 0; i < count; ++i) {
    if (beams[i].role != BeamSample::Role::kCore || !(beams[i].intensity > 0.0)) continue;
    w_sum += beams[i].intensity;
    a_sum += beams[i].intensity * beams[i].angle;
  }
  if (!(w_sum > 0.0)) return false;
  *bearing = a_sum / w_sum;
  return true;
}

// Range of the centre implied by one front-surface hit at angle offset phi
// from the centre's bearing: the far root of |r u(phi) - rc u(0)| = R,
//   rc = r cos(phi) + sqrt(R^2 - (r sin(phi))^2).
// Weighted by how central the hit is (grazing hits amplify bearing errors).
bool CentreRange(const BeamSample* beams, int count, double bearing, const CentreOptions& options,
                 const Directions& dirs, double* range, int* used) {
  const double R = options.reflector_radius;
  const double cb = std::cos(bearing), sb = std::sin(bearing);
  double w_sum = 0.0, r_sum = 0.0;
  int n = 0;
  double nearest_r = 0.0, nearest_phi = 1e300;
  for (int i = 0; i < count; ++i) {
    const BeamSample& b = beams[i];
    if (b.role != BeamSample::Role::kCore || !UsableRange(b.range)) continue;
    const double phi = b.angle - bearing;
    if (std::abs(phi) < nearest_phi) {
      nearest_phi = std::abs(phi);
      nearest_r = b.range;
    }
    // sin and cos of phi from the beam's direction and the bearing's.
    const double sin_phi = dirs.valid ? dirs.s[i] * cb - dirs.c[i] * sb : std::sin(phi);
    const double cos_phi = dirs.valid ? dirs.c[i] * cb + dirs.s[i] * sb : std::cos(phi);
    const double lateral = b.range * sin_phi / R;  // share of the radius
    if (std::abs(lateral) > options.max_grazing_fraction) continue;
    const double w = 1.0 - lateral * lateral;
    r_sum += w * (b.range * cos_phi + R * std::sqrt(1.0 - lateral * lateral));
    w_sum += w;
    ++n;
  }
  if (n > 0 && w_sum > 0.0) {
    *range = r_sum / w_sum;
    *used = n;
    return true;
  }
  if (nearest_phi < 1e300) {  // only grazing hits: the nearest one plus the radius
    *range = nearest_r + R;
    *used = 1;
    return true;
  }
  return false;
}

double FitRms(const BeamSample* beams, int count, const Directions& dirs, const Eigen::Vector2d& c, double R,
              int* n_out) {
  double sum = 0.0;
  int n = 0;
  for (int i = 0; i < count; ++i) {
    if (beams[i].role != BeamSample::Role::kCore || !UsableRange(beams[i].range)) continue;
    const double f = (PolarAt(beams, dirs, i) - c).norm() - R;
    sum += f * f;
    ++n;
  }
  *n_out = n;
  return n >= 2 ? std::sqrt(sum / n) : 0.0;
}

// Gauss-Newton on c with residuals |p_i - c| - R; false if it does not settle
// near the initial guess (then the caller keeps the Gaussian estimate).
bool CircleFit(const BeamSample* beams, int count, const CentreOptions& options, const Directions& dirs,
               Eigen::Vector2d* centre) {
  const double R = options.reflector_radius;
  Eigen::Vector2d c = *centre;
  const Eigen::Vector2d c0 = c;
  int n = 0;
  for (int i = 0; i < count; ++i)
    if (beams[i].role == BeamSample::Role::kCore && UsableRange(beams[i].range)) ++n;
  if (n < 3) return false;  // the tangential position is not observable
  for (int it = 0; it < options.circle_iterations; ++it) {
    Eigen::Matrix2d H = Eigen::Matrix2d::Zero();
    Eigen::Vector2d g = Eigen::Vector2d::Zero();
    for (int i = 0; i < count; ++i) {
      if (beams[i].role != BeamSample::Role::kCore || !UsableRange(beams[i].range)) continue;
      const Eigen::Vector2d d = PolarAt(beams, dirs, i) - c;
      const double dn = d.norm();
      if (!(dn > 1e-9)) continue;
      const Eigen::Vector2d J = -d / dn;  // d(|p - c| - R)/dc
      H += J * J.transpose();
      g += J * (dn - R);
    }
    if (!(H.determinant() > 1e-12 * H.trace() * H.trace())) return false;
    const Eigen::Vector2d step = -H.ldlt().solve(g);
    if (!step.allFinite()) return false;
    c += step;
    if (step.norm() < 1e-8) break;
  }
  if (!c.allFinite() || (c - c0).norm() > R) return false;
  *centre = c;
  return true;
}

}  // namespace

const char* ToString(CentreMethod m) {
  switch (m) {
    case CentreMethod::kGaussian:
      return "gaussian";
    case CentreMethod::kCircleFit:
      return "circle_fit";
  }
  return "?";
}

// Weighted least squares of log(I) = p1 u^2 + p2 u + p3 over the window
// (weights I^2, Guo 2011: they undo the noise amplification of the log at
// dim samples); the vertex u* = -p2 / (2 p1) is used analytically.
namespace {

// *flanked: whether dimmer core beams lie on both sides of the plateau.
bool PeakBearing(const BeamSample* beams, int count, int peak, double* bearing, int* plateau, bool* flanked) {
  if (beams == nullptr || count <= 0) return false;
  peak = std::clamp(peak, 0, count - 1);
  // A plateau of equal tops (saturation, integer ties) is one maximum.
  int left = peak, right = peak;
  const double top = beams[peak].intensity;
  while (left > 0 && beams[left - 1].intensity >= top) --left;
  while (right + 1 < count && beams[right + 1].intensity >= top) ++right;
  *plateau = right - left + 1;
  *flanked = left > 0 && right + 1 < count && beams[left - 1].role == BeamSample::Role::kCore &&
             beams[right + 1].role == BeamSample::Role::kCore;
  // The window covers the whole lit cluster and one beam beyond (paper eq. 5
  // fits the whole cluster: a noisy or clipped flat top then cannot pull the
  // vertex towards one flank), and at least +-2 beams around the maximum.
  int first_core = count, last_core = -1;
  for (int i = 0; i < count; ++i) {
    if (beams[i].role != BeamSample::Role::kCore) continue;
    first_core = std::min(first_core, i);
    last_core = i;
  }
  int lo = left - kGaussianHalfWindow, hi = right + kGaussianHalfWindow;
  if (last_core >= 0) {
    lo = std::min(lo, first_core - 1);
    hi = std::max(hi, last_core + 1);
  }
  lo = std::max(0, lo);
  hi = std::min(count - 1, hi);
  const double a0 = 0.5 * (beams[left].angle + beams[right].angle);
  const double h = count > 1 ? (beams[count - 1].angle - beams[0].angle) / (count - 1) : 1.0;
  if (hi - lo >= 2 && h != 0.0 && std::isfinite(h)) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    int used = 0;
    for (int i = lo; i <= hi; ++i) {
      const double I = beams[i].intensity;
      if (!(I > 0.0) || !std::isfinite(I)) continue;
      const double u = (beams[i].angle - a0) / h;  // in beams, centred on the peak
      const Eigen::Vector3d phi(u * u, u, 1.0);
      const double w = I * I;
      A += w * phi * phi.transpose();
      b += w * phi * std::log(I);
      ++used;
    }
    if (used >= 3) {
      const Eigen::Vector3d p = A.ldlt().solve(b);
      if (p.allFinite() && p(0) < 0.0) {
        const double u_star = -p(1) / (2.0 * p(0));
        const double u_lo = (beams[lo].angle - a0) / h, u_hi = (beams[hi].angle - a0) / h;
        if (u_star >= std::min(u_lo, u_hi) && u_star <= std::max(u_lo, u_hi)) {
          *bearing = a0 + u_star * h;
          return true;
        }
      }
    }
  }
  if (CentroidBearing(beams, count, bearing)) return true;
  if (!(top > 0.0)) return false;
  *bearing = beams[peak].angle;
  return true;
}

}  // namespace

bool GaussianPeakBearing(const BeamSample* beams, int count, int peak, double* bearing) {
  int plateau = 0;
  bool flanked = false;
  return PeakBearing(beams, count, peak, bearing, &plateau, &flanked);
}

bool EstimateCentre(const BeamSample* beams, int count, int peak, const CentreOptions& options,
                    CentreEstimate* estimate) {
  if (beams == nullptr || count <= 0 || estimate == nullptr) return false;
  double bearing = beams[std::clamp(peak, 0, count - 1)].angle;
  int plateau = 0;
  bool flanked = false;
  if (!PeakBearing(beams, count, peak, &bearing, &plateau, &flanked)) return false;
  Directions dirs;
  BeamDirections(beams, count, &dirs);
  double range = 0.0;
  int used = 0;
  if (!CentreRange(beams, count, bearing, options, dirs, &range, &used)) return false;
  Eigen::Vector2d c = Polar(range, bearing);
  // A plateau of equal tops (saturation) that reaches the cluster's edge has
  // lost the intensity flank on that side and the vertex is pulled to the
  // other (4.8 mrad in extractor_test's SaturatedPlateau): the ranges (circle
  // fit) then give the bearing. With dimmer beams on both sides the
  // whole-cluster log-parabola measured better (reflo_sim, 2 m: 0.50 vs
  // 1.17 mrad std), so it is kept there.
  const bool saturated = plateau >= kMinSaturatedPlateau && !flanked;
  if ((options.method == CentreMethod::kCircleFit || saturated) && CircleFit(beams, count, options, dirs, &c)) {
    range = c.norm();
    bearing = std::atan2(c.y(), c.x());
    // Keep the caller's unwrapped angle convention (the fit returns (-pi, pi]).
    const double ref = beams[std::clamp(peak, 0, count - 1)].angle;
    bearing += 2.0 * kPi * std::round((ref - bearing) / (2.0 * kPi));
  }
  int n = 0;
  estimate->fit_rms = FitRms(beams, count, dirs, c, options.reflector_radius, &n);
  estimate->used_points = options.method == CentreMethod::kCircleFit && n >= 3 ? n : used;
  estimate->range = range;
  estimate->bearing = bearing;
  estimate->p_lidar = c;
  return std::isfinite(range) && std::isfinite(bearing) && c.allFinite();
}

}  // namespace reflo
