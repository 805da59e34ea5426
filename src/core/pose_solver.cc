#include "reflo/core/pose_solver.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>  // ClassifyGeometry
#include <cmath>

namespace reflo {
namespace {

// Points closer than this to their centroid (RMS) carry no rotation: m.
constexpr double kCoincidentSpread = 1e-6;
// Reciprocal condition number below which the normal equations are singular.
constexpr double kMinReciprocalCondition = 1e-12;

bool Finite(const Eigen::Vector2d& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }

}  // namespace

const char* ToString(SolveStatus s) {
  switch (s) {
    case SolveStatus::kOk:
      return "ok";
    case SolveStatus::kTooFewPoints:
      return "too few points";
    case SolveStatus::kDegenerate:
      return "degenerate";
    case SolveStatus::kNonFinite:
      return "non-finite input";
  }
  return "?";
}

const char* ToString(Geometry g) {
  switch (g) {
    case Geometry::kGood:
      return "good";
    case Geometry::kTwoPoints:
      return "two points";
    case Geometry::kCollinear:
      return "collinear";
    case Geometry::kCoincident:
      return "coincident";
  }
  return "?";
}

// In 2D the Kabsch/Umeyama SVD of H = sum w a b^T with the det(R) = +1
// correction has the closed form theta = atan2(sum w (a x b), sum w (a . b))
// (a, b centred): the same minimiser as eq. 29-33, without an iterative SVD.
SolveStatus SolveRigid2D(const PointPair* pairs, int count, Pose2* T_target_source, double* rms) {
  if (pairs == nullptr || count < 2) return SolveStatus::kTooFewPoints;
  double w_sum = 0.0;
  Eigen::Vector2d mean_s = Eigen::Vector2d::Zero();
  Eigen::Vector2d mean_t = Eigen::Vector2d::Zero();
  int used = 0;
  for (int i = 0; i < count; ++i) {
    const PointPair& p = pairs[i];
    if (!Finite(p.p_source) || !Finite(p.p_target) || !std::isfinite(p.weight))
      return SolveStatus::kNonFinite;
    if (p.weight <= 0.0) continue;
    w_sum += p.weight;
    mean_s += p.weight * p.p_source;
    mean_t += p.weight * p.p_target;
    ++used;
  }
  if (used < 2) return SolveStatus::kTooFewPoints;
  mean_s /= w_sum;
  mean_t /= w_sum;

  double dot = 0.0, cross = 0.0, spread_s = 0.0, spread_t = 0.0;
  for (int i = 0; i < count; ++i) {
    const PointPair& p = pairs[i];
    if (p.weight <= 0.0) continue;
    const Eigen::Vector2d a = p.p_source - mean_s;
    const Eigen::Vector2d b = p.p_target - mean_t;
    dot += p.weight * a.dot(b);
    cross += p.weight * (a.x() * b.y() - a.y() * b.x());
    spread_s += p.weight * a.squaredNorm();
    spread_t += p.weight * b.squaredNorm();
  }
  spread_s /= w_sum;
  spread_t /= w_sum;
  const double min_spread2 = kCoincidentSpread * kCoincidentSpread;
  if (spread_s < min_spread2 || spread_t < min_spread2) return SolveStatus::kDegenerate;
  // |(dot, cross)| is the larger singular value sum; near zero the rotation is undetermined.
  if (std::hypot(dot, cross) < 1e-9 * w_sum * std::sqrt(spread_s * spread_t)) return SolveStatus::kDegenerate;

  const double theta = std::atan2(cross, dot);
  const double c = std::cos(theta), s = std::sin(theta);
  const Eigen::Vector2d t(mean_t.x() - (c * mean_s.x() - s * mean_s.y()),
                          mean_t.y() - (s * mean_s.x() + c * mean_s.y()));
  const Pose2 T(t.x(), t.y(), theta);
  if (!T.allFinite()) return SolveStatus::kNonFinite;
  if (rms != nullptr) {
    double sum = 0.0;
    for (int i = 0; i < count; ++i) {
      if (pairs[i].weight <= 0.0) continue;
      sum += pairs[i].weight * (pairs[i].p_target - T * pairs[i].p_source).squaredNorm();
    }
    *rms = std::sqrt(sum / w_sum);
  }
  *T_target_source = T;
  return SolveStatus::kOk;
}

Status GaussNewtonOptions::Validate() const {
  if (max_iterations < 1 || max_iterations > 100)
    return Status::InvalidInput("refinement.max_iterations must be in [1, 100], got " +
                                std::to_string(max_iterations));
  if (!(sigma_range > 0.0) || !std::isfinite(sigma_range))
    return Status::InvalidInput("refinement.sigma_range must be > 0 m, got " + std::to_string(sigma_range));
  if (!(sigma_bearing > 0.0) || !std::isfinite(sigma_bearing))
    return Status::InvalidInput("refinement.sigma_bearing must be > 0 rad, got " +
                                std::to_string(sigma_bearing));
  if (!std::isfinite(huber_delta))
    return Status::InvalidInput("refinement.huber_delta must be finite (<= 0 disables it)");
  if (!(step_tolerance >= 0.0) || !std::isfinite(step_tolerance))
    return Status::InvalidInput("refinement.step_tolerance must be >= 0, got " +
                                std::to_string(step_tolerance));
  return Status::Ok();
}

// Predicted measurement of map point p from T_map_lidar = (t, theta), with
// d = p - t: range |d|, bearing atan2(d_y, d_x) - theta.
//   d range / d t = -d^T/|d|,  d range / d theta = 0
//   d bearing / d t = (d_y, -d_x)/|d|^2,  d bearing / d theta = -1
// The residual is measured - predicted, so its Jacobian is the negative.
bool RangeBearingResidual(const RangeBearing& obs, const Pose2& T_map_lidar,
                          const GaussNewtonOptions& options, Eigen::Vector2d* residual,
                          Eigen::Matrix<double, 2, 3>* jacobian) {
  const Eigen::Vector2d d = obs.p_map - T_map_lidar.translation();
  const double r2 = d.squaredNorm();
  if (!(r2 > 1e-12) || !std::isfinite(r2)) return false;
  const double r = std::sqrt(r2);
  const double bearing_pred = std::atan2(d.y(), d.x()) - T_map_lidar.theta;
  (*residual)(0) = (obs.range - r) / options.sigma_range;
  (*residual)(1) = NormalizeAngle(obs.bearing - bearing_pred) / options.sigma_bearing;
  if (jacobian != nullptr) {
    (*jacobian)(0, 0) = d.x() / r / options.sigma_range;
    (*jacobian)(0, 1) = d.y() / r / options.sigma_range;
    (*jacobian)(0, 2) = 0.0;
    (*jacobian)(1, 0) = -d.y() / r2 / options.sigma_bearing;
    (*jacobian)(1, 1) = d.x() / r2 / options.sigma_bearing;
    (*jacobian)(1, 2) = 1.0 / options.sigma_bearing;
  }
  return true;
}

namespace {

// Huber weight of an observation from the norm of its whitened residual.
double HuberWeight(double norm, double delta) {
  if (delta <= 0.0 || norm <= delta) return 1.0;
  return delta / norm;
}

// Accumulates the normal equations at T; false on a bad observation.
bool Accumulate(const RangeBearing* obs, int count, const GaussNewtonOptions& options, const Pose2& T,
                Eigen::Matrix3d* H, Eigen::Vector3d* g, double* cost) {
  H->setZero();
  g->setZero();
  *cost = 0.0;
  Eigen::Vector2d e;
  Eigen::Matrix<double, 2, 3> J;
  for (int i = 0; i < count; ++i) {
    if (!RangeBearingResidual(obs[i], T, options, &e, &J)) return false;
    const double w = HuberWeight(e.norm(), options.huber_delta);
    *H += w * J.transpose() * J;
    *g += w * J.transpose() * e;
    *cost += w * e.squaredNorm();
  }
  return true;
}

// The pivots of the LDLT of a symmetric positive definite H bound its
// conditioning cheaply (no eigen-decomposition per step).
bool WellConditioned(const Eigen::LDLT<Eigen::Matrix3d>& ldlt) {
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return false;
  const Eigen::Vector3d d = ldlt.vectorD();
  const double d_max = d.maxCoeff(), d_min = d.minCoeff();
  return d_max > 0.0 && std::isfinite(d_max) && d_min > kMinReciprocalCondition * d_max;
}

}  // namespace

SolveStatus RefinePoseRangeBearing(const RangeBearing* obs, int count, const GaussNewtonOptions& options,
                                   Pose2* T_map_lidar, Eigen::Matrix3d* covariance, double* rms) {
  if (obs == nullptr || count < 2) return SolveStatus::kTooFewPoints;
  if (!T_map_lidar->allFinite()) return SolveStatus::kNonFinite;
  for (int i = 0; i < count; ++i) {
    if (!Finite(obs[i].p_map) || !std::isfinite(obs[i].range) || !std::isfinite(obs[i].bearing))
      return SolveStatus::kNonFinite;
  }
  Pose2 T = *T_map_lidar;
  Eigen::Matrix3d H;
  Eigen::Vector3d g;
  double cost = 0.0;
  for (int it = 0; it < options.max_iterations; ++it) {
    if (!Accumulate(obs, count, options, T, &H, &g, &cost)) return SolveStatus::kDegenerate;
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(H);
    if (!WellConditioned(ldlt)) return SolveStatus::kDegenerate;
    const Eigen::Vector3d step = -ldlt.solve(g);
    if (!step.allFinite()) return SolveStatus::kNonFinite;
    T = Pose2(T.x + step(0), T.y + step(1), T.theta + step(2));
    if (step.cwiseAbs().maxCoeff() < options.step_tolerance) break;
  }
  // Normal equations (and Huber weights) at the final estimate.
  if (!Accumulate(obs, count, options, T, &H, &g, &cost)) return SolveStatus::kDegenerate;
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(H);
  if (!WellConditioned(ldlt)) return SolveStatus::kDegenerate;
  if (!T.allFinite()) return SolveStatus::kNonFinite;
  if (covariance != nullptr) {
    const Eigen::Matrix3d cov = ldlt.solve(Eigen::Matrix3d::Identity());
    if (!cov.allFinite()) return SolveStatus::kDegenerate;
    *covariance = 0.5 * (cov + cov.transpose());
  }
  if (rms != nullptr) {
    const Pose2 T_lidar_map = T.inverse();
    double sum = 0.0;
    for (int i = 0; i < count; ++i) {
      const Eigen::Vector2d measured(obs[i].range * std::cos(obs[i].bearing),
                                     obs[i].range * std::sin(obs[i].bearing));
      sum += (measured - T_lidar_map * obs[i].p_map).squaredNorm();
    }
    *rms = std::sqrt(sum / count);
  }
  *T_map_lidar = T;
  return SolveStatus::kOk;
}

Geometry ClassifyGeometry(const Eigen::Vector2d* points, int count, double min_spread) {
  if (points == nullptr || count < 2) return Geometry::kCoincident;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (int i = 0; i < count; ++i) {
    if (!Finite(points[i])) return Geometry::kCoincident;
    mean += points[i];
  }
  mean /= count;
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector2d a = points[i] - mean;
    scatter += a * a.transpose();
  }
  scatter /= count;
  const double min2 = min_spread * min_spread;
  // Trace = mean squared distance from the centroid.
  if (scatter.trace() < min2) return Geometry::kCoincident;
  if (count == 2) return Geometry::kTwoPoints;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(scatter, Eigen::EigenvaluesOnly);
  if (eig.eigenvalues()(0) < min2) return Geometry::kCollinear;
  return Geometry::kGood;
}

}  // namespace reflo
