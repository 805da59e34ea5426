// A uniform grid over the map's reflectors, built once per map, so that a
// radius query costs the same on a 100- or a 10,000-reflector map.
#ifndef REFLO_CORE_MAP_INDEX_H_
#define REFLO_CORE_MAP_INDEX_H_

#include <vector>

#include <Eigen/Core>

#include "reflo/core/types.h"

namespace reflo {

class MapIndex {
 public:
  MapIndex() = default;
  // cell: grid cell size, m (> 0).
  MapIndex(const ReflectorMap& map, double cell);

  // Appends to *out (not cleared) the indices of reflectors within radius of p_map.
  // Allocation-free once *out has the capacity.
  void QueryRadius(const Eigen::Vector2d& p_map, double radius, std::vector<int>* out) const;
  // Index of the nearest reflector within radius, or -1.
  int Nearest(const Eigen::Vector2d& p_map, double radius, double* distance = nullptr) const;

  int size() const { return static_cast<int>(points_.size()); }
  const Eigen::Vector2d& point(int i) const { return points_[i]; }

 private:
  bool CellRange(const Eigen::Vector2d& p, double radius, int* x0, int* y0, int* x1, int* y1) const;

  std::vector<Eigen::Vector2d> points_;
  double cell_ = 1.0;
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  int nx_ = 0, ny_ = 0;
  std::vector<int> cell_start_;  // CSR layout: reflectors of cell c are order_[start[c]..start[c+1])
  std::vector<int> order_;
};

}  // namespace reflo

#endif  // REFLO_CORE_MAP_INDEX_H_
