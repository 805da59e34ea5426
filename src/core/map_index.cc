#include "reflo/core/map_index.h"

#include <algorithm>
#include <cmath>

namespace reflo {

MapIndex::MapIndex(const ReflectorMap& map, double cell) : cell_(cell) {
  points_.reserve(map.reflectors.size());
  for (const Reflector& r : map.reflectors) points_.push_back(r.position);
  if (points_.empty()) return;
  Eigen::Vector2d lo = points_[0], hi = points_[0];
  for (const auto& p : points_) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  origin_ = lo;
  // The grid is capped so that a degenerate huge map cannot exhaust memory;
  // cells then grow, which only costs speed.
  const double kMaxCells = 4e6;
  const double span_x = hi.x() - lo.x(), span_y = hi.y() - lo.y();
  while ((span_x / cell_ + 1) * (span_y / cell_ + 1) > kMaxCells) cell_ *= 2.0;
  nx_ = static_cast<int>(span_x / cell_) + 1;
  ny_ = static_cast<int>(span_y / cell_) + 1;
  std::vector<int> counts(static_cast<size_t>(nx_) * ny_ + 1, 0);
  std::vector<int> cell_of(points_.size());
  for (size_t i = 0; i < points_.size(); ++i) {
    const int cx = std::min(nx_ - 1, static_cast<int>((points_[i].x() - lo.x()) / cell_));
    const int cy = std::min(ny_ - 1, static_cast<int>((points_[i].y() - lo.y()) / cell_));
    cell_of[i] = cy * nx_ + cx;
    ++counts[cell_of[i] + 1];
  }
  for (size_t c = 1; c < counts.size(); ++c) counts[c] += counts[c - 1];
  cell_start_ = counts;
  order_.resize(points_.size());
  std::vector<int> fill(counts.begin(), counts.end() - 1);
  for (size_t i = 0; i < points_.size(); ++i) order_[fill[cell_of[i]]++] = static_cast<int>(i);
}

bool MapIndex::CellRange(const Eigen::Vector2d& p, double radius, int* x0, int* y0, int* x1,
                         int* y1) const {
  // Clamped in double before the cast: a far-away (but finite) query must not overflow int.
  const double fx0 = std::floor((p.x() - radius - origin_.x()) / cell_);
  const double fy0 = std::floor((p.y() - radius - origin_.y()) / cell_);
  const double fx1 = std::floor((p.x() + radius - origin_.x()) / cell_);
  const double fy1 = std::floor((p.y() + radius - origin_.y()) / cell_);
  if (fx1 < 0 || fy1 < 0 || fx0 > nx_ - 1 || fy0 > ny_ - 1) return false;
  *x0 = static_cast<int>(std::max(0.0, fx0));
  *y0 = static_cast<int>(std::max(0.0, fy0));
  *x1 = static_cast<int>(std::min<double>(nx_ - 1, fx1));
  *y1 = static_cast<int>(std::min<double>(ny_ - 1, fy1));
  return true;
}

void MapIndex::QueryRadius(const Eigen::Vector2d& p, double radius, std::vector<int>* out) const {
  if (points_.empty() || !(radius >= 0.0) || !p.allFinite()) return;
  const double r2 = radius * radius;
  int x0, y0, x1, y1;
  if (!CellRange(p, radius, &x0, &y0, &x1, &y1)) return;
  for (int cy = y0; cy <= y1; ++cy) {
    for (int cx = x0; cx <= x1; ++cx) {
      const int c = cy * nx_ + cx;
      for (int k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
        const int i = order_[k];
        if ((points_[i] - p).squaredNorm() <= r2) out->push_back(i);
      }
    }
  }
}

int MapIndex::Nearest(const Eigen::Vector2d& p, double radius, double* distance) const {
  if (points_.empty() || !(radius >= 0.0) || !p.allFinite()) return -1;
  int best = -1;
  double best_d2 = radius * radius;
  int x0, y0, x1, y1;
  if (!CellRange(p, radius, &x0, &y0, &x1, &y1)) return -1;
  for (int cy = y0; cy <= y1; ++cy) {
    for (int cx = x0; cx <= x1; ++cx) {
      const int c = cy * nx_ + cx;
      for (int k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
        const int i = order_[k];
        const double d2 = (points_[i] - p).squaredNorm();
        if (d2 <= best_d2) {
          best_d2 = d2;
          best = i;
        }
      }
    }
  }
  if (best >= 0 && distance) *distance = std::sqrt(best_d2);
  return best;
}

}  // namespace reflo
