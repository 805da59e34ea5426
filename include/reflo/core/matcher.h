// Navigation matching (paper 2.4.2): detections (LiDAR frame at the scan end)
// against the map around the predicted LiDAR pose.
//  - kGatedNearestNeighbour: each detection's gate grows with its range and the
//    prediction uncertainty (sigma units, capped); all gated pairs go into one
//    optimal one-to-one assignment, where leaving a detection unmatched costs
//    the gate.
//  - kPaperWeight: w = |dd| * |da| (eq. 23-25) with the range and bearing gates,
//    the smallest w per detection, nearest detections first, taken greedily.
// Allocation-free after construction.
#ifndef REFLO_CORE_MATCHER_H_
#define REFLO_CORE_MATCHER_H_

#include <Eigen/Core>
#include <vector>

#include "reflo/core/assignment.h"
#include "reflo/core/localizer_options.h"
#include "reflo/core/map_index.h"
#include "reflo/core/pose2.h"

namespace reflo {

struct Match {
  int detection = -1;
  int map_index = -1;
  double cost = 0.0;  // squared sigma distance (GNN) or w (paper), for diagnostics
};

class NavigationMatcher {
 public:
  // index must outlive the matcher. max_detections sizes the buffers.
  NavigationMatcher(const MatchOptions& options, const MapIndex* index, int max_detections);

  // p_lidar: detections in the LiDAR frame at the scan end. inflation >= 1
  // widens the prediction uncertainty (after missed scans). Clears *matches.
  void Associate(const std::vector<Eigen::Vector2d>& p_lidar, const Pose2& T_map_lidar, double inflation,
                 std::vector<Match>* matches);
  // The same with the prediction's 1-sigma given directly (position m, heading
  // rad; each raised to at least the options' per-scan values).
  void AssociateWithSigma(const std::vector<Eigen::Vector2d>& p_lidar, const Pose2& T_map_lidar,
                          double sigma_xy, double sigma_theta, std::vector<Match>* matches);

 private:
  void AssociateGnn(const std::vector<Eigen::Vector2d>& p_lidar, const Pose2& T_map_lidar, double sxy,
                    double sth, std::vector<Match>* matches);
  void AssociatePaper(const std::vector<Eigen::Vector2d>& p_lidar, const Pose2& T_map_lidar, double inflation,
                      std::vector<Match>* matches);
  // The assignment of costs_ (n rows, cols = m real + n dummy columns at
  // cost gate2) into row_to_col_, solved per connected component of rows
  // that share a gated reflector: the dummies are interchangeable, so the
  // components are independent, and most are one detection with one
  // reflector (the whole matrix cost a tenth of a 30-reflector scan).
  bool AssignByComponent(int n, int m, double gate2, double out);

  MatchOptions options_;
  const MapIndex* index_;
  int max_detections_;
  int max_columns_;
  Assignment assignment_;
  std::vector<int> query_;
  std::vector<int> rows_;       // detection of each cost row
  std::vector<int> columns_;    // map index of each cost column
  std::vector<int> column_of_;  // per map reflector: its column, or -1 (reset after use)
  std::vector<double> costs_;
  std::vector<int> row_to_col_;
  std::vector<double> sigma2_;  // per row
  std::vector<int> parent_;     // per row: union-find over rows sharing a column
  std::vector<int> column_row_; // per column: the first row gated to it, or -1
  std::vector<int> comp_rows_, comp_cols_;
  std::vector<double> comp_costs_;
  std::vector<int> comp_assign_;
  std::vector<int> order_;
  std::vector<char> taken_;  // per map reflector, paper mode
};

}  // namespace reflo

#endif  // REFLO_CORE_MATCHER_H_
