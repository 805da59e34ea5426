// Centre of one reflector cylinder from the beams of its cluster.
//
// Two estimators (issue 3 stage 2):
//  - kGaussian: the paper's Gaussian fit of log-intensity (eq. 5-10) done
//    properly: the analytic vertex of the log-parabola (no quantised argmax),
//    and the range taken to the cylinder's CENTRE (each beam's range is
//    converted to the centre range it implies for a circle of radius R).
//    The log-parabola spans the whole lit cluster plus one beam each side;
//    a saturated plateau that reaches the cluster's edge (no flank on one
//    side) takes its bearing from the circle fit instead.
//  - kCircleFit: Gauss-Newton on the centre c with residuals |p_i - c| - R over
//    the cluster's points; with fewer than three usable points the tangential
//    position is not observable, so the Gaussian bearing is used.
// Both work on beams given in a contiguous array with unwrapped angles; the
// extractor handles the +-180 deg wrap before calling.
#ifndef REFLO_CORE_CENTRE_ESTIMATOR_H_
#define REFLO_CORE_CENTRE_ESTIMATOR_H_

#include <Eigen/Core>

namespace reflo {

enum class CentreMethod {
  kGaussian,   // paper eq. 5-10, analytic vertex, radius-compensated range
  kCircleFit,  // known-radius circle fit of the cluster's points
};

const char* ToString(CentreMethod m);

// One beam handed to the centre estimator.
struct BeamSample {
  double angle = 0.0;      // rad, sensor frame, unwrapped (monotonic along the array)
  double range = 0.0;      // m; <= 0 or non-finite: no usable range
  double intensity = 0.0;  // scanner units
  // kCore: on the cylinder's front (used for range and circle fit).
  // kContext: a neighbour outside the cluster, or an edge beam that hit the
  // background; only its intensity may shape the Gaussian fit.
  enum class Role { kCore, kContext } role = Role::kCore;
};

struct CentreOptions {
  CentreMethod method = CentreMethod::kGaussian;  // chosen by measurement, see centre_estimator_test.cc
  double reflector_radius = 0.040;                // m
  int circle_iterations = 5;                      // Gauss-Newton steps of the circle fit
  // Circle-fit points whose range is implausible for the beam's angle offset
  // (|r sin(phi)| beyond this share of R) are grazing hits: left out.
  double max_grazing_fraction = 0.95;  // dimensionless, (0, 1]
};

struct CentreEstimate {
  Eigen::Vector2d p_lidar = Eigen::Vector2d::Zero();  // m, cylinder centre
  double range = 0.0;                                 // m, of the centre
  double bearing = 0.0;                               // rad, same (unwrapped) angle convention as the input
  double fit_rms = 0.0;  // m, RMS of |p_i - c| - R over the core points (0 with < 2 points)
  int used_points = 0;   // core points that entered the range / circle estimate
};

// Bearing of the intensity peak, rad, from the log-parabola vertex over the
// samples around `peak` (context samples included). Falls back to the
// intensity-weighted centroid of the core samples when the parabola does not
// open downwards or its vertex leaves the window. Returns false only when no
// sample has positive intensity.
bool GaussianPeakBearing(const BeamSample* beams, int count, int peak, double* bearing);

// Estimates the centre; returns false when no core sample has a usable range.
// `peak` is the index of the brightest core sample.
bool EstimateCentre(const BeamSample* beams, int count, int peak, const CentreOptions& options,
                    CentreEstimate* estimate);

}  // namespace reflo

#endif  // REFLO_CORE_CENTRE_ESTIMATOR_H_
