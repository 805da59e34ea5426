// Pose solves from matched reflectors (paper 2.5):
//  - SolveRigid2D: weighted Kabsch/Umeyama without scale (eq. 26-33, the "SVD
//    pose"), closed form.
//  - RefinePoseRangeBearing: a few Gauss-Newton steps on the beam-aligned
//    range/bearing residuals, with the 3x3 covariance of the result.
//  - ClassifyGeometry: whether the points constrain a pose at all.
// No allocation; inputs are plain arrays.
#ifndef REFLO_CORE_POSE_SOLVER_H_
#define REFLO_CORE_POSE_SOLVER_H_

#include <Eigen/Core>

#include "reflo/common/status.h"
#include "reflo/core/pose2.h"

namespace reflo {

// Paired points for the SVD pose solve (paper eq. 26-33).
struct PointPair {
  Eigen::Vector2d p_source = Eigen::Vector2d::Zero();  // m, e.g. p_lidar
  Eigen::Vector2d p_target = Eigen::Vector2d::Zero();  // m, e.g. p_map
  double weight = 1.0;                                 // >= 0, relative
};

enum class SolveStatus {
  kOk,
  kTooFewPoints,  // fewer than 2 pairs with positive weight
  kDegenerate,    // coincident points (no rotation information) or ill-conditioned normal equations
  kNonFinite,     // NaN/inf in the input
};

const char* ToString(SolveStatus s);

// Weighted Kabsch/Umeyama without scale: T_target_source minimising
// sum w_i |p_target_i - T * p_source_i|^2. rms (may be null) is the weighted
// RMS of the residuals, m. On any status but kOk, *T_target_source and *rms
// are left unchanged. With exactly 2 points the transform is determined but
// fragile: check ClassifyGeometry before trusting it.
SolveStatus SolveRigid2D(const PointPair* pairs, int count, Pose2* T_target_source, double* rms);

// One matched reflector for the range/bearing refinement.
struct RangeBearing {
  Eigen::Vector2d p_map = Eigen::Vector2d::Zero();  // m, mapped cylinder centre
  double range = 0.0;                               // m, measured range of the centre in the LiDAR frame
  double bearing = 0.0;                             // rad, measured bearing in the LiDAR frame
};

struct GaussNewtonOptions {
  int max_iterations = 5;        // Gauss-Newton steps at most
  double sigma_range = 0.005;    // m, 1-sigma range noise of a centre
  double sigma_bearing = 0.001;  // rad, 1-sigma bearing noise of a centre
  // Huber threshold on the whitened residual (sigma units); <= 0 disables it.
  double huber_delta = 3.0;
  // Stop when a step moves less than this, m (and rad for theta).
  double step_tolerance = 1e-7;

  Status Validate() const;
};

// Residual (measured - predicted) whitened by the sigmas, and its Jacobian
// with respect to (x, y, theta) of T_map_lidar. Exposed for the numeric
// Jacobian test. Returns false when the map point coincides with the LiDAR.
bool RangeBearingResidual(const RangeBearing& obs, const Pose2& T_map_lidar,
                          const GaussNewtonOptions& options, Eigen::Vector2d* residual,
                          Eigen::Matrix<double, 2, 3>* jacobian);

// Gauss-Newton on the range/bearing residuals from the initial *T_map_lidar.
// covariance (may be null): (J^T W J)^-1 at the solution for (x, y, theta)
// of T_map_lidar, with W from sigma_range / sigma_bearing as given (NOT
// rescaled by the residuals; the Huber weights of the last step are
// included). rms (may be null): RMS of the Euclidean distances between
// measured and predicted centres, m. Needs 2+ observations (3 unknowns,
// 2 residuals each); on any status but kOk the outputs are unchanged.
SolveStatus RefinePoseRangeBearing(const RangeBearing* obs, int count, const GaussNewtonOptions& options,
                                   Pose2* T_map_lidar, Eigen::Matrix3d* covariance, double* rms);

// Geometry check used before trusting a solve.
enum class Geometry {
  kGood,
  kTwoPoints,   // exactly two distinct points: determined but fragile
  kCollinear,   // three or more, but their spread across the best line is below min_spread
  kCoincident,  // fewer than two points, or all within min_spread of their centroid
};

const char* ToString(Geometry g);

// min_spread, m: the RMS distance from the centroid (coincident test) and the
// RMS distance across the principal axis (collinear test) must reach it.
// Non-finite points are treated as coincident.
Geometry ClassifyGeometry(const Eigen::Vector2d* points, int count, double min_spread);

}  // namespace reflo

#endif  // REFLO_CORE_POSE_SOLVER_H_
