// The offline batch estimator: keyframe poses, reflector coordinates and the
// LiDAR mount in one Ceres problem (refinement-notes.md), with re-association,
// annealed robust loss, observability checks and marginal covariances.
#ifndef REFLO_REFINE_REFINER_H_
#define REFLO_REFINE_REFINER_H_

#include <array>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "reflo/common/status.h"
#include "reflo/core/types.h"
#include "reflo/refine/refine_data.h"
#include "reflo/refine/refine_options.h"

namespace reflo::refine {

enum class ReflectorState {
  kRefined,     // estimated from the data
  kFixed,       // --fixed: held at its surveyed position
  kNotSeen,     // never associated: kept at its nominal position
  kWeak,        // seen too rarely or poorly determined: kept at nominal
};

struct ReflectorEstimate {
  int id = 0;
  Eigen::Vector2d nominal = Eigen::Vector2d::Zero();  // m, input map
  Eigen::Vector2d refined = Eigen::Vector2d::Zero();  // m, output map
  bool has_covariance = false;
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();  // m^2, absolute (includes the map-frame gauge)
  // m^2, relative to the rest of the map (the others held): what decides
  // whether the data determine this reflector at all.
  Eigen::Matrix2d relative_covariance = Eigen::Matrix2d::Zero();
  double radius = 0.0;            // m, in the output map
  bool radius_estimated = false;  // raw beams with an estimated radius (else the map's)
  int observations = 0;  // inlier observations in the final solve
  int outliers = 0;      // dropped after the last round
  ReflectorState state = ReflectorState::kNotSeen;
};

// The text of the warning that counts RefineResult::new_reflectors ("N" +
// this + what was done with them); `reflo survey` words its own.
inline constexpr const char* kUnmappedReflectorsWarning = " unmapped reflector(s) seen in the logs";

struct NewReflector {
  int id = 0;  // assigned id when added (max id + n), else the would-be id
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  // m, map frame
  int detections = 0;
  double spread = 0.0;  // m, RMS distance of the detections from the centre
};

enum class MountComponentState {
  kEstimated,
  kHeldNoExcitation,  // the logs lack the motion that would determine it
  kHeldUnobservable,  // the covariance check found it undetermined
};

struct RoundSummary {
  std::string label;        // "round 1", ..., "final (outliers dropped)"
  double loss_scale = 0.0;  // sigma units
  int iterations = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  int observations = 0;
  int associations_changed = 0;
  std::string brief_report;
};

struct RefineResult {
  ReflectorMap map;  // the output map
  Mount mount;       // the output mount (sigma set for every component)
  std::array<MountComponentState, 3> mount_state{};  // x, y, yaw
  std::array<std::string, 3> mount_reason;           // why a component is held
  std::vector<ReflectorEstimate> reflectors;         // in input-map order
  std::vector<NewReflector> new_reflectors;
  std::vector<std::string> warnings;
  std::vector<RoundSummary> rounds;
  // Metric residual norms (m) of every associated observation: with the input
  // map and mount (poses solved) and after refinement (inliers and outliers).
  std::vector<double> residuals_before;
  std::vector<double> residuals_after;
  double rms_before = 0.0;  // m
  double rms_after = 0.0;   // m
  double range_sigma = 0.0;    // m, after rescaling
  double bearing_sigma = 0.0;  // rad, after rescaling
  double beam_range_sigma = 0.0;  // m, raw beams, after rescaling
  double reduced_chi2 = 0.0;
  std::vector<Pose2> keyframe_poses;  // refined T_map_vehicle per keyframe
};

// Progress lines for long runs (iterations, cost); may be empty.
using ProgressFn = std::function<void(const std::string&)>;

// fixed_ids: surveyed reflectors held constant (>= 2, well apart, or none).
// Errors: kInvalidInput for an unknown fixed id, a single fixed reflector or
// too few observations; kInternal when Ceres fails.
StatusOr<RefineResult> Refine(const RefineData& data, const ReflectorMap& nominal_map, const Mount& nominal_mount,
                              const std::vector<int>& fixed_ids, const RefineOptions& options,
                              const ProgressFn& progress = {});

const char* ToString(ReflectorState s);
const char* ToString(MountComponentState s);

}  // namespace reflo::refine

#endif  // REFLO_REFINE_REFINER_H_
