#include "reflo/core/initializer.h"

#include <algorithm>
#include <cmath>

#include "reflo/core/pose_solver.h"

namespace reflo {
namespace {

constexpr int kMaxHypotheses = 16;
// Pairs shorter than this carry too little heading information to seed a hypothesis, m.
constexpr double kMinBaseLength = 0.5;

// Interior angle at `apex` of the triangle (apex, b, c), rad.
double AngleAt(const Eigen::Vector2d& apex, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const Eigen::Vector2d u = b - apex, v = c - apex;
  return std::atan2(std::abs(u.x() * v.y() - u.y() * v.x()), u.dot(v));
}

}  // namespace

const char* ToString(InitOutcome o) {
  switch (o) {
    case InitOutcome::kLocked:
      return "locked";
    case InitOutcome::kTooFewDetections:
      return "too_few_detections";
    case InitOutcome::kNoHypothesis:
      return "no_hypothesis";
    case InitOutcome::kAmbiguous:
      return "ambiguous";
  }
  return "?";
}

Initializer::Initializer(const InitOptions& options, const ReflectorMap& map, double grid_cell)
    : options_(options), index_(map, grid_cell) {
  map_points_.reserve(map.reflectors.size());
  for (const Reflector& r : map.reflectors) map_points_.push_back(r.position);
  const int n = static_cast<int>(map_points_.size());
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      const double d = (map_points_[a] - map_points_[b]).norm();
      if (d >= kMinBaseLength && d <= options_.max_pair_distance)
        pairs_.push_back({static_cast<float>(d), a, b});
    }
  }
  std::sort(pairs_.begin(), pairs_.end(),
            [](const MapPair& x, const MapPair& y) { return x.length < y.length; });
  base_.reserve(64);
  det_.reserve(1024);
  inlier_map_.reserve(1024);
  query_.reserve(map_points_.size());
  used_map_.assign(map_points_.size(), 0);
  top_.reserve(kMaxHypotheses + 1);
}

int Initializer::Verify(const Pose2& T, double* sq_sum, bool record) {
  const double gate2 = options_.verify_gate * options_.verify_gate;
  // A hypothesis matters only if it can reach the best score minus the margin.
  const double needed = std::max<double>(options_.min_reflectors,
                                         top_.empty() ? 0.0 : top_[0].score - options_.ambiguity_margin);
  int inliers = 0;
  *sq_sum = 0.0;
  const int n = static_cast<int>(det_.size());
  for (int k = 0; k < n; ++k) {
    if (!record && inliers + (n - k) < needed) return -1;
    double d = 0.0;
    const int m = index_.Nearest(T * det_[k], options_.verify_gate, &d);
    if (record) inlier_map_[k] = -1;
    if (m < 0) continue;
    if (record) {
      if (used_map_[m]) continue;  // one detection per reflector
      used_map_[m] = 1;
      inlier_map_[k] = m;
    }
    ++inliers;
    *sq_sum += std::min(d * d, gate2);
  }
  return inliers;
}

int Initializer::MissingVisible(const Pose2& T) {
  query_.clear();
  index_.QueryRadius(T.translation(), options_.visible_range, &query_);
  int missing = 0;
  for (int m : query_) {
    if (!used_map_[m]) ++missing;
  }
  return missing;
}

void Initializer::Keep(const Hypothesis& h) {
  for (auto& t : top_) {
    const bool same =
        (t.T_map_lidar.translation() - h.T_map_lidar.translation()).norm() < options_.distinct_translation &&
        std::abs(NormalizeAngle(t.T_map_lidar.theta - h.T_map_lidar.theta)) < options_.distinct_rotation;
    if (same) {
      if (h.score > t.score) t = h;
      std::sort(top_.begin(), top_.end(),
                [](const Hypothesis& a, const Hypothesis& b) { return a.score > b.score; });
      return;
    }
  }
  if (static_cast<int>(top_.size()) < kMaxHypotheses) {
    top_.push_back(h);
  } else if (h.score > top_.back().score) {
    top_.back() = h;
  } else {
    return;
  }
  std::sort(top_.begin(), top_.end(),
            [](const Hypothesis& a, const Hypothesis& b) { return a.score > b.score; });
}

InitResult Initializer::Run(const std::vector<Eigen::Vector2d>& p_lidar, const SearchRegion* region) {
  const double region_r2 = region ? region->radius * region->radius : 0.0;
  InitResult result;
  det_.clear();
  for (const auto& p : p_lidar) {
    if (p.allFinite() && p.norm() > 0.05 && static_cast<int>(det_.size()) < static_cast<int>(det_.capacity()))
      det_.push_back(p);
  }
  // Nearest first: verification then counts the most reliable detections first.
  std::sort(det_.begin(), det_.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.squaredNorm() < b.squaredNorm();
  });
  inlier_map_.resize(det_.size());
  const int n = static_cast<int>(det_.size());
  if (n < options_.min_reflectors || map_points_.size() < 3) {
    result.outcome = InitOutcome::kTooFewDetections;
    return result;
  }
  top_.clear();
  const int nb = std::min(n, options_.max_base_detections);
  for (int i = 0; i < nb; ++i) {
    for (int j = i + 1; j < nb; ++j) {
      const Eigen::Vector2d dij = det_[j] - det_[i];
      const double d = dij.norm();
      if (d < kMinBaseLength || d > options_.max_pair_distance + options_.pair_distance_tolerance) continue;
      // The third detection for the triangle-angle test: the nearest other one
      // whose angle at i lies inside the trusted window.
      int k3 = -1;
      double angle_det = 0.0;
      for (int k = 0; k < nb && k3 < 0; ++k) {
        if (k == i || k == j) continue;
        const double a = AngleAt(det_[i], det_[j], det_[k]);
        if (a >= options_.min_angle && a <= options_.max_angle) {
          k3 = k;
          angle_det = a;
        }
      }
      auto it = std::lower_bound(pairs_.begin(), pairs_.end(), d - options_.pair_distance_tolerance,
                                 [](const MapPair& p, double v) { return p.length < v; });
      for (; it != pairs_.end() && it->length <= d + options_.pair_distance_tolerance; ++it) {
        for (int flip = 0; flip < 2; ++flip) {
          const int a = flip ? it->b : it->a;
          const int b = flip ? it->a : it->b;
          const Eigen::Vector2d mab = map_points_[b] - map_points_[a];
          const double theta = std::atan2(mab.y(), mab.x()) - std::atan2(dij.y(), dij.x());
          const Pose2 R(0.0, 0.0, theta);
          const Eigen::Vector2d t = 0.5 * (map_points_[a] + map_points_[b]) - R * (0.5 * (det_[i] + det_[j]));
          const Pose2 T(t.x(), t.y(), theta);
          if (region && (t - region->center).squaredNorm() > region_r2) continue;
          if (k3 >= 0) {
            // Eq. 13-17: the third reflector must exist in the map and form the same angle.
            const int m3 = index_.Nearest(T * det_[k3], options_.verify_gate);
            if (m3 < 0 || m3 == a || m3 == b) continue;
            const double angle_map = AngleAt(map_points_[a], map_points_[b], map_points_[m3]);
            if (std::abs(angle_map - angle_det) > options_.angle_tolerance) continue;
          }
          double sq = 0.0;
          const int inliers = Verify(T, &sq, /*record=*/false);
          ++result.hypotheses;
          if (inliers < options_.min_reflectors) continue;
          // Mark the explained reflectors to count the visible ones left unexplained.
          Verify(T, &sq, /*record=*/true);
          const int missing = MissingVisible(T);
          for (int m : inlier_map_) {
            if (m >= 0) used_map_[m] = 0;
          }
          Hypothesis h;
          h.T_map_lidar = T;
          h.inliers = inliers;
          // The residual term (< 1) breaks ties between equal counts in favour of the tighter fit.
          h.score = inliers - options_.missing_penalty * missing -
                    0.1 * sq / (inliers * options_.verify_gate * options_.verify_gate);
          Keep(h);
        }
      }
    }
  }
  if (top_.empty()) {
    result.outcome = InitOutcome::kNoHypothesis;
    return result;
  }
  const Hypothesis best = top_[0];
  result.score = best.score;
  result.second_score = top_.size() > 1 ? top_[1].score : 0.0;
  result.inliers = best.inliers;
  // Least-squares fit on all inliers of the best hypothesis.
  double sq = 0.0;
  Verify(best.T_map_lidar, &sq, /*record=*/true);
  PointPair pairs[64];
  int count = 0;
  for (int k = 0; k < n; ++k) {
    const int m = inlier_map_[k];
    if (m < 0) continue;
    used_map_[m] = 0;
    if (count < 64) pairs[count++] = PointPair{det_[k], map_points_[m], 1.0};
  }
  Pose2 T = best.T_map_lidar;
  double rms = 0.0;
  if (SolveRigid2D(pairs, count, &T, &rms) != SolveStatus::kOk) {
    T = best.T_map_lidar;
    rms = std::sqrt(sq / std::max(1, best.inliers));
  }
  result.T_map_lidar = T;
  result.rms = rms;
  result.outcome = (top_.size() > 1 && best.score - top_[1].score < options_.ambiguity_margin)
                       ? InitOutcome::kAmbiguous
                       : InitOutcome::kLocked;
  return result;
}

}  // namespace reflo
