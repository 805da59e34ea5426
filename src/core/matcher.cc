#include "reflo/core/matcher.h"

#include <algorithm>
#include <cmath>

namespace reflo {

NavigationMatcher::NavigationMatcher(const MatchOptions& options, const MapIndex* index, int max_detections)
    : options_(options), index_(index), max_detections_(std::max(1, max_detections)) {
  // A gate of at most max_gate rarely holds more than a handful of reflectors;
  // the cap keeps the assignment matrix bounded on pathological maps.
  max_columns_ = 4 * max_detections_;
  assignment_.Reserve(max_detections_, max_columns_ + max_detections_);
  query_.reserve(index_->size());
  rows_.reserve(max_detections_);
  columns_.reserve(max_columns_);
  column_of_.assign(index_->size(), -1);
  costs_.reserve(static_cast<size_t>(max_detections_) * (max_columns_ + max_detections_));
  row_to_col_.reserve(max_detections_);
  sigma2_.reserve(max_detections_);
  parent_.reserve(max_detections_);
  column_row_.reserve(max_columns_);
  comp_rows_.reserve(max_detections_);
  comp_cols_.reserve(max_columns_);
  comp_costs_.reserve(static_cast<size_t>(max_detections_) * (max_columns_ + max_detections_));
  comp_assign_.reserve(max_detections_);
  order_.reserve(max_detections_);
  taken_.assign(index_->size(), 0);
}

void NavigationMatcher::Associate(const std::vector<Eigen::Vector2d>& p_lidar, const Pose2& T_map_lidar,
                                  double inflation, std::vector<Match>* matches) {
  matches->clear();
  if (!T_map_lidar.allFinite() || index_->size() == 0) return;
  inflation = std::isfinite(inflation) ? std::max(1.0, inflation) : 1.0;
  if (options_.method == AssociationMethod::kPaperWeight) {
    AssociatePaper(p_lidar, T_map_lidar, inflation, matches);
  } else {
    AssociateGnn(p_lidar, T_map_lidar, options_.prediction_sigma_xy * inflation,
                 options_.prediction_sigma_theta * inflation, matches);
  }
}

void NavigationMatcher::AssociateWithSigma(const std::vector<Eigen::Vector2d>& p_lidar,
                                           const Pose2& T_map_lidar, double sigma_xy, double sigma_theta,
                                           std::vector<Match>* matches) {
  matches->clear();
  if (!T_map_lidar.allFinite() || index_->size() == 0) return;
  const double sxy = std::isfinite(sigma_xy) ? std::max(options_.prediction_sigma_xy, sigma_xy)
                                             : options_.prediction_sigma_xy;
  const double sth = std::isfinite(sigma_theta) ? std::max(options_.prediction_sigma_theta, sigma_theta)
                                                : options_.prediction_sigma_theta;
  if (options_.method == AssociationMethod::kPaperWeight) {
    const double rxy = options_.prediction_sigma_xy > 0.0 ? sxy / options_.prediction_sigma_xy : 1.0;
    const double rth = options_.prediction_sigma_theta > 0.0 ? sth / options_.prediction_sigma_theta : 1.0;
    AssociatePaper(p_lidar, T_map_lidar, std::max({1.0, rxy, rth}), matches);
  } else {
    AssociateGnn(p_lidar, T_map_lidar, sxy, sth, matches);
  }
}

void NavigationMatcher::AssociateGnn(const std::vector<Eigen::Vector2d>& p_lidar, const Pose2& T_map_lidar,
                                     double sxy, double sth, std::vector<Match>* matches) {
  rows_.clear();
  columns_.clear();
  sigma2_.clear();
  // Rows: detections inside (d_near, d_far); columns: the union of their gated reflectors.
  for (int i = 0; i < static_cast<int>(p_lidar.size()) && static_cast<int>(rows_.size()) < max_detections_;
       ++i) {
    const double r = p_lidar[i].norm();
    if (!(r > options_.d_near && r < options_.d_far)) continue;
    const double s2 = sxy * sxy + options_.range_sigma * options_.range_sigma + (r * sth) * (r * sth);
    const double gate = std::min(options_.max_gate, options_.gate_sigma * std::sqrt(s2));
    query_.clear();
    index_->QueryRadius(T_map_lidar * p_lidar[i], gate, &query_);
    if (query_.empty()) continue;
    rows_.push_back(i);
    sigma2_.push_back(s2);
    for (int m : query_) {
      if (column_of_[m] < 0 && static_cast<int>(columns_.size()) < max_columns_) {
        column_of_[m] = static_cast<int>(columns_.size());
        columns_.push_back(m);
      }
    }
  }
  const int n = static_cast<int>(rows_.size());
  const int m = static_cast<int>(columns_.size());
  if (n > 0) {
    // Columns m..m+n-1 are "unmatched" at the cost of the gate (in sigma^2),
    // so that a pair is taken only when it beats leaving both free.
    const int cols = m + n;
    const double gate2 = options_.gate_sigma * options_.gate_sigma;
    const double kOut = 1e9;  // outside the gate: never chosen over a dummy column
    costs_.assign(static_cast<size_t>(n) * cols, gate2);
    for (int r = 0; r < n; ++r) {
      const Eigen::Vector2d q = T_map_lidar * p_lidar[rows_[r]];
      const double gate = std::min(options_.max_gate, options_.gate_sigma * std::sqrt(sigma2_[r]));
      for (int c = 0; c < m; ++c) {
        const double d2 = (index_->point(columns_[c]) - q).squaredNorm();
        costs_[static_cast<size_t>(r) * cols + c] = d2 <= gate * gate ? d2 / sigma2_[r] : kOut;
      }
    }
    if (AssignByComponent(n, m, gate2, kOut)) {
      for (int r = 0; r < n; ++r) {
        const int c = row_to_col_[r];
        if (c < 0 || c >= m) continue;
        const double cost = costs_[static_cast<size_t>(r) * cols + c];
        if (cost >= kOut) continue;
        matches->push_back(Match{rows_[r], columns_[c], cost});
      }
    }
  }
  for (int mi : columns_) column_of_[mi] = -1;
}

bool NavigationMatcher::AssignByComponent(int n, int m, double gate2, double out) {
  const int cols = m + n;
  auto find = [this](int r) {
    while (parent_[r] != r) r = parent_[r] = parent_[parent_[r]];
    return r;
  };
  parent_.resize(n);
  for (int r = 0; r < n; ++r) parent_[r] = r;
  column_row_.assign(m, -1);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < m; ++c) {
      if (costs_[static_cast<size_t>(r) * cols + c] >= out) continue;
      if (column_row_[c] < 0) {
        column_row_[c] = r;
      } else {
        parent_[find(r)] = find(column_row_[c]);
      }
    }
  }
  row_to_col_.assign(n, -1);
  for (int root = 0; root < n; ++root) {
    if (find(root) != root) continue;
    comp_rows_.clear();
    for (int r = root; r < n; ++r) {
      if (find(r) == root) comp_rows_.push_back(r);
    }
    if (comp_rows_.size() == 1) {
      // The cheapest gated reflector, unless leaving the detection free is cheaper (the first on a tie, as
      // the full assignment scanned them).
      int best = -1;
      double best_cost = gate2;
      for (int c = 0; c < m; ++c) {
        const double cost = costs_[static_cast<size_t>(root) * cols + c];
        if (cost < out && (cost < best_cost || (best < 0 && cost <= best_cost))) {
          best = c;
          best_cost = cost;
        }
      }
      row_to_col_[root] = best;
      continue;
    }
    comp_cols_.clear();
    for (int c = 0; c < m; ++c) {
      if (column_row_[c] >= 0 && find(column_row_[c]) == root) comp_cols_.push_back(c);
    }
    const int k = static_cast<int>(comp_rows_.size()), mc = static_cast<int>(comp_cols_.size());
    const int kc = mc + k;
    comp_costs_.assign(static_cast<size_t>(k) * kc, gate2);
    for (int i = 0; i < k; ++i) {
      for (int j = 0; j < mc; ++j) {
        comp_costs_[static_cast<size_t>(i) * kc + j] = costs_[static_cast<size_t>(comp_rows_[i]) * cols + comp_cols_[j]];
      }
    }
    if (!assignment_.Solve(comp_costs_, k, kc, &comp_assign_)) return false;
    for (int i = 0; i < k; ++i) {
      const int j = comp_assign_[i];
      row_to_col_[comp_rows_[i]] = j >= 0 && j < mc ? comp_cols_[j] : -1;
    }
  }
  return true;
}

void NavigationMatcher::AssociatePaper(const std::vector<Eigen::Vector2d>& p_lidar, const Pose2& T_map_lidar,
                                       double inflation, std::vector<Match>* matches) {
  // Nearest detections first (the paper sorts D_n).
  order_.clear();
  for (int i = 0; i < static_cast<int>(p_lidar.size()) && static_cast<int>(order_.size()) < max_detections_;
       ++i) {
    const double r = p_lidar[i].norm();
    if (r > options_.d_near && r < options_.d_far) order_.push_back(i);
  }
  std::sort(order_.begin(), order_.end(),
            [&](int a, int b) { return p_lidar[a].squaredNorm() < p_lidar[b].squaredNorm(); });
  const Pose2 T_lidar_map = T_map_lidar.inverse();
  const double range_gate = options_.paper_range_gate * inflation;
  const double bearing_gate = options_.paper_bearing_gate * inflation;
  for (int i : order_) {
    const double r_det = p_lidar[i].norm();
    const double a_det = std::atan2(p_lidar[i].y(), p_lidar[i].x());
    query_.clear();
    // Every reflector whose predicted range and bearing can pass both gates.
    index_->QueryRadius(T_map_lidar * p_lidar[i], range_gate + r_det * bearing_gate, &query_);
    int best = -1;
    double best_w = options_.paper_weight_gate * inflation * inflation;
    for (int m : query_) {
      if (taken_[m]) continue;
      const Eigen::Vector2d q_lidar = T_lidar_map * index_->point(m);
      const double r_map = q_lidar.norm();
      if (!(r_map > options_.d_near && r_map < options_.d_far)) continue;
      const double dd = std::abs(r_det - r_map);
      const double da = std::abs(NormalizeAngle(a_det - std::atan2(q_lidar.y(), q_lidar.x())));
      if (dd >= range_gate || da >= bearing_gate) continue;
      const double w = dd * da;
      if (w < best_w) {
        best_w = w;
        best = m;
      }
    }
    if (best >= 0) {
      taken_[best] = 1;
      matches->push_back(Match{i, best, best_w});
    }
  }
  for (const Match& mt : *matches) taken_[mt.map_index] = 0;
}

}  // namespace reflo
