// The online localizer: one scan in, one vehicle pose out.
//
//   Scan -> ExtractReflectors -> de-skew -> associate (init or navigation) ->
//   SVD pose solve (+ optional Gauss-Newton) -> status -> LocalizationResult
//
// No I/O, no gflags/glog, no heap allocation per scan in steady state.
// This header is the seam the adapters (localize, run, refine, CAN) use;
// LocalizerOptions lives in localizer_options.h.
#ifndef REFLO_CORE_LOCALIZER_H_
#define REFLO_CORE_LOCALIZER_H_

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "reflo/common/status.h"
#include "reflo/core/fail_reason.h"
#include "reflo/core/localizer_options.h"
#include "reflo/core/types.h"

namespace reflo {

// One reflector seen in one scan, in the LiDAR frame at its own beam time.
struct Detection {
  Eigen::Vector2d p_lidar = Eigen::Vector2d::Zero();  // cylinder centre, m (radius-compensated)
  double range = 0.0;          // m, of the centre
  double bearing = 0.0;        // rad, sensor frame
  double time = 0.0;           // s, beam time of the centre
  double peak_intensity = 0.0;
  int first_beam = 0;
  int num_beams = 0;
};

// A detection matched to a map reflector.
struct Association {
  int detection = -1;    // index into LocalizationResult::detections
  int map_index = -1;    // index into the navigation map's reflectors
  int map_id = 0;        // the reflector's id
  double residual = 0.0; // m, after the solve
};

struct LocalizationResult {
  double stamp = 0.0;  // s, time of the scan's last beam
  Pose2 T_map_vehicle;
  NavStatus status = NavStatus::kNotLocalized;
  // Why the scan is not localized (status 0/4/5); kNone on status 1-3.
  FailReason reason = FailReason::kNone;
  double rms = 0.0;   // m, RMS residual of the matched reflectors
  int matched = 0;
  int detected = 0;
  bool has_covariance = false;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // x, y, theta of T_map_vehicle
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();    // vx, vy (vehicle frame, m/s), omega (rad/s)
  // Geometry of the matched map reflectors; kCollinear caps the status at kNormal.
  Geometry geometry = Geometry::kCoincident;
  // Valid until the next call of Process(); owned by the Localizer.
  const std::vector<Detection>* detections = nullptr;
  const std::vector<Association>* associations = nullptr;
};

class Localizer {
 public:
  // Validates the options and the maps once; init_map may be null (then the
  // navigation map is used for initialization).
  static StatusOr<std::unique_ptr<Localizer>> Create(const LocalizerOptions& options,
                                                     const ReflectorMap& nav_map,
                                                     const ReflectorMap* init_map,
                                                     const Pose2& T_vehicle_lidar);
  virtual ~Localizer() = default;

  // Processes one scan. Scans must come in time order.
  virtual const LocalizationResult& Process(const Scan& scan) = 0;

  // Wheel odometry, in time order; used by the motion model when present.
  virtual void AddOdometry(const OdomSample& sample) = 0;

  // Skips initialization: the vehicle is at T_map_vehicle at time stamp.
  virtual void SetPose(const Pose2& T_map_vehicle, double stamp) = 0;

  // Forgets the track and initializes again on the next scan.
  virtual void RequestReinitialization() = 0;
};

}  // namespace reflo

#endif  // REFLO_CORE_LOCALIZER_H_
