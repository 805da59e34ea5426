// `reflo survey`: a reflector map from logged drives, no map needed
// (issue 11 section 2; interfaces.md section 9).
//   1. front end: the incremental reflector SLAM (slam_front_end.h) over all
//      drives gives landmarks, rejected objects and loop closures;
//   2. gauge: --anchors recognized by constellation matching (their surveyed
//      coordinates held fixed), or --initial_pose, or else the first pose;
//   3. back end: the refinement's own pipeline with the landmarks as the
//      map: its front end (the online localizer) collects keyframes and
//      associations, and refine::Refine solves the same Ceres problem as
//      `reflo refine` (whichever residual it defaults to), with every
//      landmark free, odometry, nonholonomic priors and the mount;
//   4. identity: --drawing matched rigidly, then per reflector.
#ifndef REFLO_SURVEY_SURVEY_H_
#define REFLO_SURVEY_SURVEY_H_

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "reflo/common/status.h"
#include "reflo/core/localizer_options.h"
#include "reflo/core/types.h"
#include "reflo/refine/front_end.h"
#include "reflo/refine/refine_options.h"
#include "reflo/refine/refiner.h"
#include "reflo/survey/slam_front_end.h"
#include "reflo/survey/survey_options.h"

namespace reflo::survey {

// Drives, read as often as the pipeline needs (twice): the logs are too big to hold.
class ScanSource {
 public:
  virtual ~ScanSource() = default;
  virtual int num_logs() const = 0;
  virtual std::string label(int log) const = 0;
  // Calls fn for every scan of the log in order; kInvalidInput for an empty log.
  virtual Status Read(int log, const std::function<void(const Scan&)>& fn) const = 0;
};

struct SurveyInputs {
  const ScanSource* scans = nullptr;
  std::vector<std::vector<OdomSample>> odometry;  // per log, may be empty
  Mount mount;
  std::optional<ReflectorMap> anchors;
  std::optional<Pose2> initial_pose;  // T_map_vehicle of the first scan
  std::optional<ReflectorMap> drawing;
  LocalizerOptions localizer;
  refine::FrontEndOptions keyframes;
  refine::RefineOptions refine;
  SurveyOptions survey;
};

struct SurveyedReflector {
  int id = 0;        // output id
  int landmark = 0;  // front-end landmark id (order of first sighting)
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  // m, output frame
  bool has_sigma = false;
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();  // m^2
  int sightings = 0;     // front-end scans that saw it
  int observations = 0;  // keyframe observations in the batch solve
  refine::ReflectorState state = refine::ReflectorState::kRefined;
  bool anchor = false;
  bool on_drawing = false;
  double drawing_offset = 0.0;  // m, from its drawing position after the rigid fit
};

struct SurveyResult {
  ReflectorMap map;
  std::vector<SurveyedReflector> reflectors;  // in map order
  std::string frame_note;                     // what defines the map frame
  bool sigma_relative = false;                // sigmas relative to the rest of the map (no anchors)
  refine::RefineResult refined;
  refine::RefineData data;
  std::vector<Landmark> landmarks;
  std::vector<RejectedObject> rejected;
  std::vector<ClosureEvent> closures;
  std::vector<TrackedScan> track;  // front end, in the output frame
  std::vector<double> odometry_scale;  // per log: refined distance / odometry distance (NaN without odometry)
  std::vector<int> undetermined;       // front-end landmark ids left out: the batch could not place them
  std::vector<int> merged;             // front-end landmark ids merged into another the batch placed on top of it
  std::vector<int> drawing_not_found;  // drawing ids
  std::vector<int> not_on_drawing;     // output ids
  Pose2 T_drawing_survey;
  std::vector<std::string> warnings;
};

using ProgressFn = std::function<void(const std::string&)>;

// A survey's warnings from its batch solve's: refine's, but its count of
// unmapped reflectors (advice to use refine's --add_new) in a survey's words.
std::vector<std::string> SurveyWarnings(const refine::RefineResult& refined);

// The front end merges landmarks closer than slam.merge_distance, but two it
// made on two visits with a drifted pose between (a regular layout's long
// aisles) can be further apart there and land on one reflector in the batch
// solve (survey_warehouse: 4 pairs 4-28 mm apart). Such pairs are merged
// here: positions combined by their information (an anchor keeps its
// coordinates). Returns the landmark ids merged away.
std::vector<int> MergeCoincident(double merge_distance, std::vector<SurveyedReflector>* reflectors);

// kInvalidInput when the drives cannot determine a map (too few landmarks,
// anchors never recognized, a drawing that matches nothing).
StatusOr<SurveyResult> RunSurvey(const SurveyInputs& in, const ProgressFn& progress = {});

}  // namespace reflo::survey

#endif  // REFLO_SURVEY_SURVEY_H_
