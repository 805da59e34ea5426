// The refinement's front end: runs the online Localizer over each log with
// the nominal map and mount (and odometry when given), and keeps the
// keyframes (every keyframe_distance / keyframe_angle of motion, plus every
// scan in turns) with all their detections, associations and in-scan LiDAR
// motion, plus the wheel-odometry motion between keyframes.
#ifndef REFLO_REFINE_FRONT_END_H_
#define REFLO_REFINE_FRONT_END_H_

#include <memory>
#include <unordered_map>
#include <vector>

#include "reflo/common/status.h"
#include "reflo/core/localizer.h"
#include "reflo/core/localizer_options.h"
#include "reflo/core/types.h"
#include "reflo/refine/refine_data.h"

namespace reflo::refine {

struct FrontEndOptions {
  double keyframe_distance = 0.2;  // m of travel between keyframes
  // ... and more often where reflectors are few: a scan that matches at most
  // sparse_view_matched reflectors and moved at least min_keyframe_distance
  // is a keyframe while one of its matched reflectors has fewer than
  // min_reflector_keyframes keyframe sightings. A corridor (about 11 matched
  // per scan) then keeps nearly every scan, and its free reflectors reach
  // 0.2-0.4 mm instead of 0.4-1.7; a dense site (about 31) keeps as many as
  // before (every scan there would cost it 355 MB instead of 197).
  // min_reflector_keyframes 0 = off.
  int min_reflector_keyframes = 1000;   // keyframes per reflector
  int sparse_view_matched = 15;         // matched reflectors
  double min_keyframe_distance = 0.01;  // m
  double keyframe_angle = 0.0349;  // rad of turn between keyframes (2 deg)
  double turn_rate = 0.1;          // rad/s: at or above, every scan is a keyframe
  int min_matched = 3;             // a scan needs this many matched reflectors to be a keyframe
  double velocity_window = 0.15;   // s: the LiDAR's in-scan motion from localized scans within +-this
  double odometry_max_gap = 0.2;   // s: odometry must cover a keyframe interval to within this
  // Keep each detection's beams (RefineData::beams) for raw-beam residuals;
  // a pass that only checks localization needs none.
  bool keep_beams = true;

  Status Validate() const;
};

class FrontEnd {
 public:
  // init_map may be null. The maps must outlive the FrontEnd.
  static StatusOr<std::unique_ptr<FrontEnd>> Create(const LocalizerOptions& localizer_options,
                                                    const ReflectorMap& nav_map, const ReflectorMap* init_map,
                                                    const Mount& mount, const FrontEndOptions& options);
  ~FrontEnd();

  // Starts a log (the localizer initializes afresh); odometry may be empty
  // and must be in time order.
  Status BeginLog(std::vector<OdomSample> odometry);
  // Scans of the current log, in time order.
  void Process(const Scan& scan);
  // Finishes the current log: in-scan motion and odometry deltas.
  Status EndLog();
  const RefineData& data() const { return data_; }
  RefineData TakeData() { return std::move(data_); }

 private:
  struct ScanTrack {
    double stamp = 0.0;
    bool localized = false;
    Pose2 T_map_lidar;
  };
  struct PendingDetection {
    double range, bearing, time;
    int map_id;
    int first_beam, num_beams;  // into pending_beams_
  };
  struct PendingBeam {
    double angle, time, range;  // rad sensor frame, s, m
  };
  FrontEnd(const LocalizerOptions& localizer_options, const ReflectorMap& nav_map, const ReflectorMap* init_map,
           const Mount& mount, const FrontEndOptions& options);
  void FinishKeyframes();
  void FinishOdometry();

  LocalizerOptions localizer_options_;
  const ReflectorMap& nav_map_;
  const ReflectorMap* init_map_;
  Mount mount_;
  FrontEndOptions options_;
  std::unique_ptr<Localizer> localizer_;
  RefineData data_;
  bool in_log_ = false;
  int log_ = -1;
  int scan_index_ = 0;
  std::vector<OdomSample> odometry_;
  size_t odometry_fed_ = 0;
  std::vector<ScanTrack> track_;                 // every scan of the current log
  size_t first_keyframe_of_log_ = 0;
  std::vector<std::vector<PendingDetection>> pending_;  // per keyframe of the current log
  std::vector<PendingBeam> pending_beams_;              // of the current log's pending detections
  bool has_last_keyframe_ = false;
  std::unordered_map<int, int> keyframe_sightings_;  // map id -> keyframes that matched it
  Pose2 last_keyframe_pose_;
  bool has_previous_ = false;
  Pose2 previous_pose_;
  double previous_stamp_ = 0.0;
};

}  // namespace reflo::refine

#endif  // REFLO_REFINE_FRONT_END_H_
