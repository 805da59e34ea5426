// A weak scan fused with the motion prediction: Gauss-Newton on the
// range/bearing residuals of the matched reflectors (each with its own noise)
// plus a Gaussian prior on T_map_lidar, i.e. the update step of a filter. Two
// reflectors, or a narrow cone of far ones, do not fix a pose on their own; with
// a good prediction they still halve its uncertainty where they constrain it.
// No allocation.
#ifndef REFLO_CORE_PRIOR_FUSION_H_
#define REFLO_CORE_PRIOR_FUSION_H_

#include <Eigen/Core>

#include "reflo/core/pose2.h"
#include "reflo/core/pose_solver.h"

namespace reflo {

struct FusionResult {
  Pose2 T_map_lidar;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // x, y, theta of T_map_lidar
  double innovation = 0.0;    // Mahalanobis^2 of (result - prior) under the prior covariance
  double max_residual = 0.0;  // largest whitened residual norm of an observation, sigma
  double chi2 = 0.0;          // sum of the observations' squared whitened residuals
  double rms = 0.0;           // m, RMS distance between measured and predicted centres
};

// obs[i] is whitened with sigma_range[i] / sigma_bearing[i]; options gives the
// iterations, step tolerance and Huber threshold. prior_cov must be positive
// definite. Returns kTooFewPoints for count < 1, kNonFinite on NaN input,
// kDegenerate when the normal equations are singular; *result is set only on kOk.
SolveStatus FusePoseWithPrior(const RangeBearing* obs, const double* sigma_range, const double* sigma_bearing,
                              int count, const Pose2& prior, const Eigen::Matrix3d& prior_cov,
                              const GaussNewtonOptions& options, FusionResult* result);

}  // namespace reflo

#endif  // REFLO_CORE_PRIOR_FUSION_H_
