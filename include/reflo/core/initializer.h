// Initialization (paper 2.3, done properly) and global initialization: the
// pose of a LiDAR that knows nothing, from one scan's detections and a map.
//
// Built once per map: every reflector pair up to max_pair_distance, sorted by
// length (the paper's distance vector M_distance, eq. 12). Per scan: pairs of
// the nearest detections are looked up by length (|dd| <= z_f); every
// matching map pair gives two pose hypotheses; a hypothesis must also explain
// a third detection whose triangle angle agrees within g_f (eq. 13-17, inside
// the 5..175 deg window) and is then verified against EVERY detection, with a
// penalty for mapped reflectors that should be visible but were not detected.
// When the best two distinct hypotheses score within ambiguity_margin the
// result is kAmbiguous: a wrong lock is worse than none.
#ifndef REFLO_CORE_INITIALIZER_H_
#define REFLO_CORE_INITIALIZER_H_

#include <vector>

#include <Eigen/Core>

#include "reflo/core/localizer_options.h"
#include "reflo/core/map_index.h"
#include "reflo/core/pose2.h"
#include "reflo/core/types.h"

namespace reflo {

enum class InitOutcome {
  kLocked,
  kTooFewDetections,  // fewer than min_reflectors usable detections
  kNoHypothesis,      // nothing explained min_reflectors detections
  kAmbiguous,         // two distinct poses explain the scan about equally well
};

const char* ToString(InitOutcome o);

struct InitResult {
  InitOutcome outcome = InitOutcome::kNoHypothesis;
  Pose2 T_map_lidar;
  int inliers = 0;          // detections explained by the best hypothesis
  double score = 0.0;       // inliers - missing_penalty * missing
  double second_score = 0.0;  // best distinct rival (0 when none)
  double rms = 0.0;         // m, of the inliers after the fit
  int hypotheses = 0;       // verified, for diagnostics
};

// Where a relocalization may place the LiDAR: within radius of center (map frame).
struct SearchRegion {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  // m
  double radius = 0.0;                               // m
};

class Initializer {
 public:
  Initializer(const InitOptions& options, const ReflectorMap& map, double grid_cell);

  // p_lidar: detections in the LiDAR frame (one instant). With a region, only
  // hypotheses whose LiDAR position lies inside it are scored (relocalization
  // near a prediction, heading free); ambiguity is then judged among those.
  InitResult Run(const std::vector<Eigen::Vector2d>& p_lidar, const SearchRegion* region = nullptr);

  int num_pairs() const { return static_cast<int>(pairs_.size()); }

 private:
  struct MapPair {
    float length;
    int a, b;
  };
  struct Hypothesis {
    Pose2 T_map_lidar;
    int inliers = 0;
    double score = 0.0;
  };

  // Counts the detections explained by T (early exit when best cannot be beaten).
  int Verify(const Pose2& T, double* sq_sum, bool record);
  int MissingVisible(const Pose2& T);
  void Keep(const Hypothesis& h);

  InitOptions options_;
  std::vector<Eigen::Vector2d> map_points_;
  MapIndex index_;
  std::vector<MapPair> pairs_;
  // Per-scan buffers.
  std::vector<int> base_;           // detections used for base pairs, nearest first
  std::vector<Eigen::Vector2d> det_;  // the usable detections
  std::vector<int> inlier_map_;     // per detection: map index or -1 (for the fit)
  std::vector<int> query_;
  std::vector<char> used_map_;
  std::vector<Hypothesis> top_;     // distinct hypotheses, best first
};

}  // namespace reflo

#endif  // REFLO_CORE_INITIALIZER_H_
