// Association and the pose solve of one attempt, with each observation's
// noise and the covariance that the status gates read.
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

#include "localizer_impl.h"

namespace reflo::internal {

Eigen::Matrix3d TransformCovariance(const Eigen::Matrix3d& cov_ab, const Pose2& T_a_b, const Pose2& T_b_c) {
  const double c = std::cos(T_a_b.theta), s = std::sin(T_a_b.theta);
  const double a = T_b_c.x, b = T_b_c.y;
  Eigen::Matrix3d J = Eigen::Matrix3d::Identity();
  J(0, 2) = -s * a - c * b;
  J(1, 2) = c * a - s * b;
  return J * cov_ab * J.transpose();
}

FailReason ReasonOf(Attempt a) {
  switch (a) {
    case Attempt::kOk:
      return FailReason::kNone;
    case Attempt::kFewMatches:
      return FailReason::kNoAssociation;
    case Attempt::kWeakGeometry:
    case Attempt::kPoorFit:
      return FailReason::kWeakGeometry;
    case Attempt::kRms:
      return FailReason::kRms;
  }
  return FailReason::kNoAssociation;
}

// Associates points_ around the LiDAR pose guess (gates from sxy / sth on the
// first round, the per-scan sigmas after), solves, and fills the result's
// matched/rms/covariance/associations and fix_cov_ on kOk.
Attempt LocalizerImpl::Solve(const Pose2& T_guess, double sxy, double sth, Pose2* T_map_vehicle) {
  Pose2 T = T_guess;
  double rms = 0.0;
  for (int it = 0; it < options_.matching.iterations; ++it) {
    if (it == 0) {
      matcher_.AssociateWithSigma(points_, T, sxy, sth, &matches_);
    } else {
      matcher_.Associate(points_, T, 1.0, &matches_);
    }
    if (static_cast<int>(matches_.size()) < options_.matching.min_matched) return Attempt::kFewMatches;
    if (!SolvePairs(&T, &rms)) return Attempt::kWeakGeometry;
  }
  // Drop the worst match while its residual is implausible and enough remain.
  for (int k = 0;
       k<options_.matching.max_outliers&& static_cast<int>(matches_.size())> options_.matching.min_matched;
       ++k) {
    int worst = -1;
    double worst_residual = options_.matching.outlier_residual;
    for (size_t j = 0; j < matches_.size(); ++j) {
      const double res =
          (T * points_[matches_[j].detection] - nav_index_.point(matches_[j].map_index)).norm();
      if (res > worst_residual) {
        worst_residual = res;
        worst = static_cast<int>(j);
      }
    }
    if (worst < 0) break;
    matches_.erase(matches_.begin() + worst);
    if (!SolvePairs(&T, &rms)) return Attempt::kWeakGeometry;
  }
  matched_points_.clear();
  for (const Match& m : matches_) matched_points_.push_back(nav_index_.point(m.map_index));
  const Geometry geometry =
      ClassifyGeometry(matched_points_.data(), static_cast<int>(matched_points_.size()), kMinSpread);
  if (geometry == Geometry::kCoincident || geometry == Geometry::kTwoPoints) return Attempt::kWeakGeometry;
  const double fallback_sigma = std::max(rms, options_.refinement.sigma_range);
  Eigen::Matrix3d cov_lidar =
      Eigen::Vector3d(fallback_sigma * fallback_sigma, fallback_sigma * fallback_sigma,
                      options_.matching.prediction_sigma_theta * options_.matching.prediction_sigma_theta)
          .asDiagonal();
  if (options_.solve.method == SolveMethod::kSvdGaussNewton) {
    BuildObservations();
    Pose2 T_gn = T;
    Eigen::Matrix3d cov;
    double rms_gn = 0.0;
    if (RefinePoseRangeBearing(observations_.data(), static_cast<int>(observations_.size()),
                               options_.refinement, &T_gn, &cov, &rms_gn) == SolveStatus::kOk &&
        T_gn.allFinite() && cov.allFinite()) {
      T = T_gn;
      rms = rms_gn;
      result_.has_covariance = true;
      result_.covariance = TransformCovariance(cov, T, T_lidar_vehicle_);
      cov_lidar = HonestCovariance(T, rms);
      const double sigma = std::sqrt(std::max(0.0, cov_lidar(0, 0) + cov_lidar(1, 1)));
      if (!(sigma <= options_.status.max_position_sigma)) {
        // Residuals that alone widen a good geometry past the gate say the
        // scan is bent (a wrong de-skew), not that it is weak.
        if (!(sigma <= options_.status.max_position_sigma * ResidualScale(rms))) return Attempt::kWeakGeometry;
        *T_map_vehicle = T * T_lidar_vehicle_;
        return Attempt::kPoorFit;
      }
    }
  }
  if (!(rms <= options_.status.normal_rms) || !T.allFinite()) return Attempt::kRms;
  FillAssociations(T);
  result_.matched = static_cast<int>(matches_.size());
  result_.rms = rms;
  result_.geometry = geometry;
  fix_cov_ = TransformCovariance(cov_lidar, T, T_lidar_vehicle_);
  *T_map_vehicle = T * T_lidar_vehicle_;
  return Attempt::kOk;
}

// SVD pose of the current matches_ from *T; false when the solve fails.
bool LocalizerImpl::SolvePairs(const std::vector<Eigen::Vector2d>& points, Pose2* T, double* rms) {
  pairs_.clear();
  for (const Match& m : matches_)
    pairs_.push_back(PointPair{points[m.detection], nav_index_.point(m.map_index), 1.0});
  Pose2 T_new = *T;
  if (SolveRigid2D(pairs_.data(), static_cast<int>(pairs_.size()), &T_new, rms) != SolveStatus::kOk)
    return false;
  *T = T_new;
  return true;
}

void LocalizerImpl::FillAssociations(const Pose2& T_map_lidar) {
  associations_.clear();
  for (const Match& m : matches_) {
    Association a;
    a.detection = m.detection;
    a.map_index = m.map_index;
    a.map_id = nav_map_.reflectors[m.map_index].id;
    a.residual = (T_map_lidar * points_[m.detection] - nav_index_.point(m.map_index)).norm();
    associations_.push_back(a);
  }
}

// observations_ (range/bearing of matches_) with each detection's own noise (CentreSigmas).
void LocalizerImpl::BuildObservations() {
  observations_.clear();
  obs_sigma_range_.clear();
  obs_sigma_bearing_.clear();
  for (const Match& m : matches_) {
    const Eigen::Vector2d& p = points_[m.detection];
    observations_.push_back(RangeBearing{nav_index_.point(m.map_index), p.norm(), std::atan2(p.y(), p.x())});
    double sigma_range = 0.0, sigma_bearing = 0.0;
    CentreSigmas(detections_[m.detection], &sigma_range, &sigma_bearing);
    obs_sigma_range_.push_back(sigma_range);
    obs_sigma_bearing_.push_back(sigma_bearing);
  }
}

// A reflector only one or two beams wide has its bearing quantised to the
// beam (uniform over a step: step / sqrt(12)) and, as the hit point may lie
// anywhere on the cylinder's front, its range uncertain by range_radii * R.
void LocalizerImpl::CentreSigmas(const Detection& d, double* sigma_range, double* sigma_bearing,
                                 double range_radii) const {
  const double quantisation = beam_step_ / std::sqrt(12.0) / std::max(1, d.num_beams);
  *sigma_bearing = std::hypot(options_.refinement.sigma_bearing, quantisation);
  *sigma_range = d.num_beams <= 2 ? std::hypot(options_.refinement.sigma_range, range_radii * reflector_radius_)
                                  : options_.refinement.sigma_range;
}

// Covariance of T_map_lidar for the matched observations (BuildObservations'
// noise), scaled up when the residuals are larger than the range noise.
Eigen::Matrix3d LocalizerImpl::HonestCovariance(const Pose2& T_map_lidar, double rms) const {
  Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
  GaussNewtonOptions gn = options_.refinement;
  for (size_t k = 0; k < observations_.size(); ++k) {
    gn.sigma_bearing = obs_sigma_bearing_[k];
    gn.sigma_range = obs_sigma_range_[k];
    Eigen::Vector2d r;
    Eigen::Matrix<double, 2, 3> J;
    if (RangeBearingResidual(observations_[k], T_map_lidar, gn, &r, &J)) info += J.transpose() * J;
  }
  const double scale = ResidualScale(rms);
  const Eigen::Matrix3d cov = info.inverse() * (scale * scale);
  return cov.allFinite() ? cov : Eigen::Matrix3d::Identity() * std::numeric_limits<double>::infinity();
}

}  // namespace reflo::internal
