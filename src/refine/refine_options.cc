// Validation of the refinement's options, apart from the solver so that the
// config reader can check a `refine:` section without linking Ceres.
#include "reflo/refine/refine_options.h"

#include <cmath>
#include <string>
#include <utility>

#include "reflo/refine/front_end.h"

namespace reflo::refine {

Status RefineOptions::Validate() const {
  auto positive = [](double v, const char* name) -> Status {
    if (!(v > 0.0) || !std::isfinite(v))
      return Status::InvalidInput(std::string("refine option ") + name + " must be > 0");
    return Status::Ok();
  };
  for (auto [v, n] : {std::pair{range_sigma, "range_sigma"},
                      {bearing_sigma, "bearing_sigma"},
                      {beam_range_sigma, "beam_range_sigma"},
                      {radius_sigma, "radius_sigma"},
                      {max_beam_range, "max_beam_range"},
                      {lateral_sigma, "lateral_sigma"},
                      {map_sigma, "map_sigma"},
                      {odometry_translation_sigma_min, "odometry_translation_sigma_min"},
                      {odometry_rotation_sigma_min, "odometry_rotation_sigma_min"},
                      {max_motion_gap, "max_motion_gap"},
                      {association_chi2, "association_chi2"},
                      {outlier_threshold, "outlier_threshold"},
                      {max_mount_sigma_xy, "max_mount_sigma_xy"},
                      {max_mount_sigma_yaw, "max_mount_sigma_yaw"},
                      {max_reflector_sigma, "max_reflector_sigma"},
                      {drawing_sigma_xy, "drawing_sigma_xy"},
                      {drawing_sigma_yaw, "drawing_sigma_yaw"},
                      {function_tolerance, "function_tolerance"},
                      {new_reflector_cluster_radius, "new_reflector_cluster_radius"}}) {
    Status s = positive(v, n);
    if (!s.ok()) return s;
  }
  if (accel_sigma < 0.0 || yaw_accel_sigma < 0.0 || (accel_sigma > 0.0) != (yaw_accel_sigma > 0.0)) {
    return Status::InvalidInput(
        "refine options accel_sigma / yaw_accel_sigma must both be > 0, or both 0 (off)");
  }
  if (odometry_translation_sigma_per_m < 0.0 || odometry_rotation_sigma_per_m < 0.0) {
    return Status::InvalidInput("refine odometry sigma per metre must be >= 0");
  }
  if (!(max_incidence > 0.0 && max_incidence < 1.5)) {
    return Status::InvalidInput("refine option max_incidence must be in (0, 1.5) rad (below 86 deg)");
  }
  if (!(beam_exit_width >= 0.0) || !(beam_divergence >= 0.0) || !std::isfinite(beam_exit_width) ||
      !std::isfinite(beam_divergence)) {
    return Status::InvalidInput("refine options beam_exit_width and beam_divergence must be >= 0");
  }
  if (loss_scales.empty()) return Status::InvalidInput("refine option loss_scales must not be empty");
  for (double s : loss_scales) {
    if (!(s > 0.0)) return Status::InvalidInput("refine option loss_scales: every scale must be > 0");
  }
  if (max_rounds < 1 || max_iterations < 1 || num_threads < 1 || min_observations < 1 ||
      new_reflector_min_detections < 1) {
    return Status::InvalidInput(
        "refine options max_rounds, max_iterations, num_threads, min_observations, "
        "new_reflector_min_detections must be >= 1");
  }
  if (max_intermediate_iterations < 0) {
    return Status::InvalidInput(
        "refine option max_intermediate_iterations must be >= 0 (0 = max_iterations)");
  }
  if (!(association_change_tolerance >= 0.0 && association_change_tolerance < 1.0)) {
    return Status::InvalidInput("refine option association_change_tolerance must be in [0, 1)");
  }
  if (min_fixed_separation < 0.0 || min_distance_for_yaw < 0.0 || min_turn_for_x < 0.0 ||
      new_reflector_min_distance < 0.0) {
    return Status::InvalidInput(
        "refine options min_fixed_separation, min_distance_for_yaw, min_turn_for_x, "
        "new_reflector_min_distance must be >= 0");
  }
  return Status::Ok();
}

Status FrontEndOptions::Validate() const {
  if (!(keyframe_distance > 0.0) || !(keyframe_angle > 0.0) || !(turn_rate > 0.0) ||
      !(velocity_window > 0.0) || !(odometry_max_gap > 0.0)) {
    return Status::InvalidInput(
        "front end options keyframe_distance, keyframe_angle, turn_rate, velocity_window, odometry_max_gap "
        "must be > 0");
  }
  if (min_matched < 2) return Status::InvalidInput("front end option min_matched must be >= 2");
  if (min_reflector_keyframes < 0 || sparse_view_matched < 0 || !(min_keyframe_distance >= 0.0)) {
    return Status::InvalidInput(
        "front end options min_reflector_keyframes, sparse_view_matched, min_keyframe_distance must be >= 0");
  }
  return Status::Ok();
}

}  // namespace reflo::refine
