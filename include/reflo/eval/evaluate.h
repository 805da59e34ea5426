// Error statistics of a run against ground truth: poses, maps, mounts.
// Pure statistics (Eigen only, no I/O); `reflo evaluate` reads the files.
#ifndef REFLO_EVAL_EVALUATE_H_
#define REFLO_EVAL_EVALUATE_H_

#include <vector>

#include "reflo/common/status.h"
#include "reflo/core/types.h"

namespace reflo {

struct EvaluateOptions {
  // A pose row and a truth row match when their stamps differ by at most this, s.
  double stamp_tolerance = 1e-4;
  // A scan reported as localized (status 1-3) with a position error above
  // this is counted as "false confidence", m.
  double false_confidence_threshold = 0.100;

  Status Validate() const;
};

struct PoseErrorStats {
  // Row counts over every pose row.
  int scans = 0;                 // pose rows
  int with_truth = 0;            // pose rows with a truth row within the tolerance
  int without_truth = 0;         // pose rows without one (reported, not dropped silently)
  int truth_rows = 0;            // rows of the truth file
  int localized = 0;             // status 1-3
  int failures = 0;              // status 4-5
  int not_localized = 0;         // status 0
  double localized_share = 0.0;  // localized / scans, 0..1 (0 when there are no scans)

  // Over localized scans that have truth (`evaluated` of them); zero when none.
  int evaluated = 0;
  double position_mean = 0.0;  // m
  double position_rms = 0.0;   // m
  double position_p95 = 0.0;   // m, nearest-rank 95th percentile
  double position_max = 0.0;   // m
  double heading_mean = 0.0;   // rad, mean |wrapped heading error|
  double heading_max = 0.0;    // rad
  double x_mean_abs = 0.0;     // m, mean |x error| (map frame)
  double x_max_abs = 0.0;      // m
  double y_mean_abs = 0.0;     // m
  double y_max_abs = 0.0;      // m
  double worst_stamp = 0.0;    // s, stamp of the largest position error
  // Localized scans (with truth) whose position error exceeds the threshold.
  int false_confidence = 0;
};

// Matches rows by stamp (both lists in time order) and computes the stats.
PoseErrorStats EvaluatePoses(const std::vector<PoseRecord>& poses, const std::vector<PoseRecord>& truth,
                             const EvaluateOptions& options = {});

struct MapErrorStats {
  int matched = 0;                       // ids in both maps
  double rms = 0.0;                      // m, RMS position error over matched ids
  double mean = 0.0;                     // m
  double max = 0.0;                      // m
  int worst_id = 0;                      // id of the largest error (0 when none matched)
  // RMS after the rigid motion (rotation + translation) that best aligns the
  // estimate with the truth: the error of the map's shape, whatever its frame.
  // A refinement without surveyed reflectors fixes the frame only to the
  // drawing's mean, so this is the measure of what it can determine. 0 when
  // fewer than 2 ids match.
  double rms_aligned = 0.0;              // m
  std::vector<int> missing_in_estimate;  // truth ids the estimate lacks
  std::vector<int> extra_in_estimate;    // estimate ids the truth lacks
};

MapErrorStats CompareMaps(const ReflectorMap& estimate, const ReflectorMap& truth);

struct MountErrorStats {
  double dx = 0.0;        // m, estimate - truth
  double dy = 0.0;        // m
  double dyaw = 0.0;      // rad, wrapped
  double position = 0.0;  // m, |(dx, dy)|
  // |error| / sigma per axis when the estimate carries sigma (else 0).
  bool has_sigma = false;
  double x_sigmas = 0.0;
  double y_sigmas = 0.0;
  double yaw_sigmas = 0.0;
};

MountErrorStats CompareMounts(const Mount& estimate, const Mount& truth);

}  // namespace reflo

#endif  // REFLO_EVAL_EVALUATE_H_
