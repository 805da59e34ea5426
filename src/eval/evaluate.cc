#include "reflo/eval/evaluate.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include <Eigen/Geometry>

namespace reflo {

Status EvaluateOptions::Validate() const {
  if (!(stamp_tolerance >= 0.0) || !std::isfinite(stamp_tolerance)) {
    return Status::InvalidInput("stamp_tolerance must be a non-negative number of seconds");
  }
  if (!(false_confidence_threshold > 0.0) || !std::isfinite(false_confidence_threshold)) {
    return Status::InvalidInput("false_confidence_threshold must be a positive number of metres");
  }
  return Status::Ok();
}

namespace {

// Nearest-rank percentile of sorted values: the smallest value with at least
// p of the values at or below it.
double Percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0.0;
  // The epsilon keeps 0.95 * 100 (94.999... or 95.000...1 in binary) at rank 95.
  const size_t rank = static_cast<size_t>(std::ceil(p * static_cast<double>(sorted.size()) - 1e-9));
  return sorted[std::clamp<size_t>(rank, 1, sorted.size()) - 1];
}

}  // namespace

PoseErrorStats EvaluatePoses(const std::vector<PoseRecord>& poses, const std::vector<PoseRecord>& truth,
                             const EvaluateOptions& options) {
  PoseErrorStats st;
  st.scans = static_cast<int>(poses.size());
  st.truth_rows = static_cast<int>(truth.size());
  std::vector<double> errors;
  errors.reserve(poses.size());
  double sum = 0.0, sum_sq = 0.0, heading_sum = 0.0, x_sum = 0.0, y_sum = 0.0;
  size_t j = 0;  // first truth row not yet behind the current pose
  for (const PoseRecord& p : poses) {
    const int code = static_cast<int>(p.status);
    if (code == 0) {
      ++st.not_localized;
    } else if (code >= 4) {
      ++st.failures;
    } else {
      ++st.localized;
    }
    while (j < truth.size() && truth[j].stamp < p.stamp - options.stamp_tolerance) ++j;
    // The nearest of the rows within the tolerance.
    size_t best = truth.size();
    for (size_t k = j; k < truth.size() && truth[k].stamp <= p.stamp + options.stamp_tolerance; ++k) {
      if (best == truth.size() ||
          std::fabs(truth[k].stamp - p.stamp) < std::fabs(truth[best].stamp - p.stamp)) {
        best = k;
      }
    }
    if (best == truth.size()) {
      ++st.without_truth;
      continue;
    }
    ++st.with_truth;
    if (!IsLocalized(p.status)) continue;
    const Pose2& T = p.T_map_vehicle;
    const Pose2& T_true = truth[best].T_map_vehicle;
    const double dx = T.x - T_true.x, dy = T.y - T_true.y;
    const double e = std::hypot(dx, dy);
    const double heading = std::fabs(NormalizeAngle(T.theta - T_true.theta));
    errors.push_back(e);
    sum += e;
    sum_sq += e * e;
    heading_sum += heading;
    x_sum += std::fabs(dx);
    y_sum += std::fabs(dy);
    if (e > st.position_max || st.evaluated == 0) {
      st.position_max = e;
      st.worst_stamp = p.stamp;
    }
    st.heading_max = std::max(st.heading_max, heading);
    st.x_max_abs = std::max(st.x_max_abs, std::fabs(dx));
    st.y_max_abs = std::max(st.y_max_abs, std::fabs(dy));
    if (e > options.false_confidence_threshold) ++st.false_confidence;
    ++st.evaluated;
  }
  if (st.scans > 0) st.localized_share = static_cast<double>(st.localized) / st.scans;
  if (st.evaluated > 0) {
    const double n = st.evaluated;
    st.position_mean = sum / n;
    st.position_rms = std::sqrt(sum_sq / n);
    st.heading_mean = heading_sum / n;
    st.x_mean_abs = x_sum / n;
    st.y_mean_abs = y_sum / n;
    std::sort(errors.begin(), errors.end());
    st.position_p95 = Percentile(errors, 0.95);
  }
  return st;
}

MapErrorStats CompareMaps(const ReflectorMap& estimate, const ReflectorMap& truth) {
  MapErrorStats st;
  std::map<int, Eigen::Vector2d> truth_by_id;
  for (const Reflector& r : truth.reflectors) truth_by_id[r.id] = r.position;
  std::map<int, bool> seen;
  double sum = 0.0, sum_sq = 0.0;
  std::vector<Eigen::Vector2d> est, tru;  // matched pairs, for the aligned RMS
  for (const Reflector& r : estimate.reflectors) {
    const auto it = truth_by_id.find(r.id);
    if (it == truth_by_id.end()) {
      st.extra_in_estimate.push_back(r.id);
      continue;
    }
    seen[r.id] = true;
    est.push_back(r.position);
    tru.push_back(it->second);
    const double e = (r.position - it->second).norm();
    sum += e;
    sum_sq += e * e;
    if (st.matched == 0 || e > st.max) {
      st.max = e;
      st.worst_id = r.id;
    }
    ++st.matched;
  }
  for (const auto& [id, position] : truth_by_id) {
    if (!seen.count(id)) st.missing_in_estimate.push_back(id);
  }
  std::sort(st.extra_in_estimate.begin(), st.extra_in_estimate.end());
  if (st.matched > 0) {
    st.mean = sum / st.matched;
    st.rms = std::sqrt(sum_sq / st.matched);
  }
  if (st.matched >= 2) {
    // 2D Procrustes: the rotation that best maps the centred estimate onto the
    // centred truth, then the centroids' offset.
    Eigen::Vector2d ce = Eigen::Vector2d::Zero(), ct = Eigen::Vector2d::Zero();
    for (size_t i = 0; i < est.size(); ++i) {
      ce += est[i];
      ct += tru[i];
    }
    ce /= static_cast<double>(est.size());
    ct /= static_cast<double>(tru.size());
    double dot = 0.0, cross = 0.0;
    for (size_t i = 0; i < est.size(); ++i) {
      const Eigen::Vector2d a = est[i] - ce, b = tru[i] - ct;
      dot += a.dot(b);
      cross += a.x() * b.y() - a.y() * b.x();
    }
    const Eigen::Rotation2Dd R(std::atan2(cross, dot));
    double aligned_sq = 0.0;
    for (size_t i = 0; i < est.size(); ++i) aligned_sq += (R * (est[i] - ce) + ct - tru[i]).squaredNorm();
    st.rms_aligned = std::sqrt(aligned_sq / static_cast<double>(est.size()));
  }
  return st;
}

MountErrorStats CompareMounts(const Mount& estimate, const Mount& truth) {
  MountErrorStats st;
  st.dx = estimate.T_vehicle_lidar.x - truth.T_vehicle_lidar.x;
  st.dy = estimate.T_vehicle_lidar.y - truth.T_vehicle_lidar.y;
  st.dyaw = NormalizeAngle(estimate.T_vehicle_lidar.theta - truth.T_vehicle_lidar.theta);
  st.position = std::hypot(st.dx, st.dy);
  if (estimate.has_sigma) {
    st.has_sigma = true;
    auto ratio = [](double e, double s) { return s > 0.0 ? std::fabs(e) / s : (e == 0.0 ? 0.0 : HUGE_VAL); };
    st.x_sigmas = ratio(st.dx, estimate.sigma.x());
    st.y_sigmas = ratio(st.dy, estimate.sigma.y());
    st.yaw_sigmas = ratio(st.dyaw, estimate.sigma.z());
  }
  return st;
}

}  // namespace reflo
