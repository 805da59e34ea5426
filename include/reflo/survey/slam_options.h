// Knobs of the survey's incremental reflector SLAM (front end), SI units,
// each with its default. The tracking itself (extraction, motion model,
// gated matching, range/bearing solve) uses the localizer's options.
#ifndef REFLO_SURVEY_SLAM_OPTIONS_H_
#define REFLO_SURVEY_SLAM_OPTIONS_H_

#include "reflo/common/status.h"

namespace reflo::survey {

struct SlamOptions {
  // A landmark is created from a candidate seen in at least min_sightings
  // scans whose LiDAR positions span at least min_baseline: one place (a
  // standstill) cannot tell a reflector from a bright spot that moves with
  // the vehicle, and a single glint is never a landmark.
  int min_sightings = 5;       // scans
  double min_baseline = 0.5;   // m
  // While the map has fewer than bootstrap_landmarks landmarks the baseline is
  // not required: the first landmarks come from the standstill at the start
  // (without them no pose is measured and nothing could ever span a baseline),
  // all candidates of that scan at once. A bright object that stands still in
  // view during the first min_sightings scans is then a landmark until the
  // see-through test below removes it.
  int bootstrap_landmarks = 3;
  // An unmatched detection continues the candidate whose latest map position
  // is within candidate_gate (latest, not mean: a moving object is followed).
  double candidate_gate = 0.10;  // m
  // Judged once a candidate has min_sightings: it moves when the means of its
  // first and last third of sightings are more than max_candidate_drift
  // apart; it is inconsistent (not one solid object) when the RMS distance of
  // its sightings from their mean exceeds max_candidate_spread.
  // Both limits grow by limit_growth_per_m per metre of the sightings' mean
  // range: a centre's noise grows with range (at 30 m the limits are 3.4x).
  // Measured on the site scenario: with fixed 3 cm limits, real reflectors
  // seen at 20-40 m while the vehicle started were refused.
  double max_candidate_drift = 0.03;   // m
  double max_candidate_spread = 0.03;  // m
  double limit_growth_per_m = 0.08;    // 1/m
  // A refused candidate whose drift exceeds this is reported as moving, else
  // as inconsistent (a biased or ghost detection).
  double moving_distance = 0.10;  // m
  // A candidate not seen for this long is closed (rejected when too few sightings).
  double candidate_timeout = 2.0;  // s
  // Matched detections whose residual after the pose solve exceeds this are dropped.
  double max_residual = 0.06;  // m
  // Vanished / inconsistent objects: a landmark within vanish_max_range of
  // the LiDAR, not detected, whose beams all return beyond its expected range
  // + pass_margin (or nothing), is "seen through". A landmark seen through in
  // at least vanish_scans scans after its last sighting has gone (a parked
  // forklift, a pallet): removed and reported as transient.
  double vanish_max_range = 15.0;  // m
  double pass_margin = 0.3;        // m
  int vanish_scans = 20;           // scans
  // Loop closure. A candidate within suspect_distance of a landmark that this
  // scan did not match may be that landmark seen with a drifted pose. Before
  // it becomes a landmark the scan is matched by constellation (pair lengths
  // and triangle angles, as the initializer does) against all landmarks, with
  // the LiDAR within closure_radius of its tracked position; a closure needs
  // an unambiguous lock on at least closure_min_inliers landmarks, and on more
  // of the scan's detections than the tracked pose matched, that moves
  // the pose by at least closure_min_shift. Smaller drifts are left to the
  // gated association and the batch solve: on the 300-reflector warehouse a
  // 3 cm limit made 14 closures whose corrections warped the map.
  double suspect_distance = 1.0;    // m
  double closure_radius = 2.0;      // m
  int closure_min_inliers = 5;      // landmarks
  double closure_min_shift = 0.15;  // m
  // Landmarks closer than this are one reflector: merged (never duplicated).
  double merge_distance = 0.15;  // m

  Status Validate() const;
};

}  // namespace reflo::survey

#endif  // REFLO_SURVEY_SLAM_OPTIONS_H_
