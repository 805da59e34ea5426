#include "reflo/core/localizer_options.h"

#include <cmath>
#include <string>

namespace reflo {
namespace {

// Builds "LocalizerOptions: <field> must be <rule> (got <value>)".
Status Bad(const char* field, const char* rule, double value) {
  return Status::InvalidInput(std::string("option ") + field + " must be " + rule + " (got " +
                              std::to_string(value) + ")");
}
bool Positive(double v) { return std::isfinite(v) && v > 0.0; }
bool NonNegative(double v) { return std::isfinite(v) && v >= 0.0; }

#define REFLO_REQUIRE(cond, field, rule, value) \
  if (!(cond)) return Bad(field, rule, value)

}  // namespace

Status InitOptions::Validate() const {
  REFLO_REQUIRE(Positive(pair_distance_tolerance), "init.pair_distance_tolerance", "> 0 m", pair_distance_tolerance);
  REFLO_REQUIRE(Positive(angle_tolerance), "init.angle_tolerance", "> 0 rad", angle_tolerance);
  REFLO_REQUIRE(NonNegative(min_angle) && min_angle < max_angle && max_angle <= kPi, "init.min_angle/max_angle",
                "0 <= min_angle < max_angle <= pi", min_angle);
  REFLO_REQUIRE(min_reflectors >= 3, "init.min_reflectors", ">= 3", min_reflectors);
  REFLO_REQUIRE(max_base_detections >= 3 && max_base_detections <= 64, "init.max_base_detections", "in [3, 64]",
                max_base_detections);
  REFLO_REQUIRE(Positive(verify_gate), "init.verify_gate", "> 0 m", verify_gate);
  REFLO_REQUIRE(Positive(max_tentative_sigma), "init.max_tentative_sigma", "> 0 m", max_tentative_sigma);
  REFLO_REQUIRE(Positive(visible_range), "init.visible_range", "> 0 m", visible_range);
  REFLO_REQUIRE(NonNegative(missing_penalty), "init.missing_penalty", ">= 0", missing_penalty);
  REFLO_REQUIRE(NonNegative(ambiguity_margin), "init.ambiguity_margin", ">= 0", ambiguity_margin);
  REFLO_REQUIRE(Positive(distinct_translation), "init.distinct_translation", "> 0 m", distinct_translation);
  REFLO_REQUIRE(Positive(distinct_rotation), "init.distinct_rotation", "> 0 rad", distinct_rotation);
  REFLO_REQUIRE(Positive(max_pair_distance), "init.max_pair_distance", "> 0 m", max_pair_distance);
  REFLO_REQUIRE(Positive(max_tentative_rms), "init.max_tentative_rms", "> 0 m", max_tentative_rms);
  return Status::Ok();
}

Status MatchOptions::Validate() const {
  REFLO_REQUIRE(NonNegative(d_near) && std::isfinite(d_far) && d_far > d_near, "matching.d_near/d_far",
                "0 <= d_near < d_far", d_near);
  REFLO_REQUIRE(NonNegative(prediction_sigma_xy), "matching.prediction_sigma_xy", ">= 0 m", prediction_sigma_xy);
  REFLO_REQUIRE(NonNegative(prediction_sigma_theta), "matching.prediction_sigma_theta", ">= 0 rad",
                prediction_sigma_theta);
  REFLO_REQUIRE(Positive(range_sigma), "matching.range_sigma", "> 0 m", range_sigma);
  REFLO_REQUIRE(Positive(gate_sigma), "matching.gate_sigma", "> 0", gate_sigma);
  REFLO_REQUIRE(Positive(max_gate), "matching.max_gate", "> 0 m", max_gate);
  REFLO_REQUIRE(Positive(paper_range_gate), "matching.paper_range_gate", "> 0 m", paper_range_gate);
  REFLO_REQUIRE(Positive(paper_bearing_gate), "matching.paper_bearing_gate", "> 0 rad", paper_bearing_gate);
  REFLO_REQUIRE(Positive(paper_weight_gate), "matching.paper_weight_gate", "> 0 m*rad", paper_weight_gate);
  REFLO_REQUIRE(min_matched >= 2, "matching.min_matched", ">= 2", min_matched);
  REFLO_REQUIRE(iterations >= 1 && iterations <= 10, "matching.iterations", "in [1, 10]", iterations);
  REFLO_REQUIRE(Positive(grid_cell), "matching.grid_cell", "> 0 m", grid_cell);
  REFLO_REQUIRE(Positive(outlier_residual), "matching.outlier_residual", "> 0 m", outlier_residual);
  REFLO_REQUIRE(max_outliers >= 0 && max_outliers <= 10, "matching.max_outliers", "in [0, 10]", max_outliers);
  return Status::Ok();
}

Status MotionOptions::Validate() const {
  REFLO_REQUIRE(history >= 2 && history <= 16, "motion.history", "in [2, 16]", history);
  REFLO_REQUIRE(Positive(max_history_gap), "motion.max_history_gap", "> 0 s", max_history_gap);
  REFLO_REQUIRE(Positive(max_speed), "motion.max_speed", "> 0 m/s", max_speed);
  REFLO_REQUIRE(Positive(max_yaw_rate), "motion.max_yaw_rate", "> 0 rad/s", max_yaw_rate);
  REFLO_REQUIRE(NonNegative(jump_slack_translation), "motion.jump_slack_translation", ">= 0 m",
                jump_slack_translation);
  REFLO_REQUIRE(NonNegative(jump_slack_rotation), "motion.jump_slack_rotation", ">= 0 rad", jump_slack_rotation);
  REFLO_REQUIRE(accel_history >= 4 && accel_history <= 16, "motion.accel_history", "in [4, 16]", accel_history);
  REFLO_REQUIRE(NonNegative(min_yaw_accel), "motion.min_yaw_accel", ">= 0 rad/s^2", min_yaw_accel);
  REFLO_REQUIRE(NonNegative(min_accel), "motion.min_accel", ">= 0 m/s^2", min_accel);
  REFLO_REQUIRE(Positive(accel_significance), "motion.accel_significance", "> 0", accel_significance);
  REFLO_REQUIRE(NonNegative(accel_horizon), "motion.accel_horizon", ">= 0 s", accel_horizon);
  REFLO_REQUIRE(NonNegative(coast_delay), "motion.coast_delay", ">= 0 s", coast_delay);
  REFLO_REQUIRE(Positive(coast_time_constant), "motion.coast_time_constant", "> 0 s", coast_time_constant);
  REFLO_REQUIRE(NonNegative(sigma_velocity), "motion.sigma_velocity", ">= 0 m/s", sigma_velocity);
  REFLO_REQUIRE(NonNegative(sigma_yaw_rate), "motion.sigma_yaw_rate", ">= 0 rad/s", sigma_yaw_rate);
  REFLO_REQUIRE(NonNegative(sigma_accel), "motion.sigma_accel", ">= 0 m/s^2", sigma_accel);
  REFLO_REQUIRE(NonNegative(sigma_yaw_accel), "motion.sigma_yaw_accel", ">= 0 rad/s^2", sigma_yaw_accel);
  REFLO_REQUIRE(NonNegative(accel_uncertainty), "motion.accel_uncertainty", ">= 0", accel_uncertainty);
  REFLO_REQUIRE(NonNegative(sigma_odom_velocity), "motion.sigma_odom_velocity", ">= 0 m/s", sigma_odom_velocity);
  REFLO_REQUIRE(NonNegative(sigma_odom_yaw_rate), "motion.sigma_odom_yaw_rate", ">= 0 rad/s", sigma_odom_yaw_rate);
  REFLO_REQUIRE(NonNegative(odom_scale_sigma), "motion.odom_scale_sigma", ">= 0", odom_scale_sigma);
  REFLO_REQUIRE(NonNegative(odom_yaw_per_metre), "motion.odom_yaw_per_metre", ">= 0 rad/m", odom_yaw_per_metre);
  REFLO_REQUIRE(NonNegative(odom_yaw_scale_sigma), "motion.odom_yaw_scale_sigma", ">= 0", odom_yaw_scale_sigma);
  return Status::Ok();
}

Status StatusOptions::Validate() const {
  REFLO_REQUIRE(Positive(excellent_rms), "status.excellent_rms", "> 0 m", excellent_rms);
  REFLO_REQUIRE(std::isfinite(good_rms) && good_rms >= excellent_rms, "status.good_rms", ">= excellent_rms",
                good_rms);
  REFLO_REQUIRE(std::isfinite(normal_rms) && normal_rms >= good_rms, "status.normal_rms", ">= good_rms",
                normal_rms);
  REFLO_REQUIRE(Positive(max_position_sigma), "status.max_position_sigma", "> 0 m", max_position_sigma);
  REFLO_REQUIRE(max_consecutive_failures >= 1, "status.max_consecutive_failures", ">= 1",
                max_consecutive_failures);
  return Status::Ok();
}

Status TrackingOptions::Validate() const {
  REFLO_REQUIRE(NonNegative(reloc_radius), "tracking.reloc_radius", ">= 0 m", reloc_radius);
  REFLO_REQUIRE(NonNegative(reloc_radius_growth), "tracking.reloc_radius_growth", ">= 0 m/s", reloc_radius_growth);
  REFLO_REQUIRE(std::isfinite(reloc_max_radius) && reloc_max_radius >= reloc_radius, "tracking.reloc_max_radius",
                ">= tracking.reloc_radius", reloc_max_radius);
  REFLO_REQUIRE(NonNegative(dead_reckoning_max_sigma), "tracking.dead_reckoning_max_sigma", ">= 0 m (0: off)",
                dead_reckoning_max_sigma);
  REFLO_REQUIRE(window_scans == 0 || (window_scans >= 3 && window_scans <= 8), "tracking.window_scans",
                "0 (off) or 3..8", window_scans);
  REFLO_REQUIRE(fuse_min_matched >= 2, "tracking.fuse_min_matched", ">= 2", fuse_min_matched);
  REFLO_REQUIRE(Positive(fuse_max_prior_sigma), "tracking.fuse_max_prior_sigma", "> 0 m", fuse_max_prior_sigma);
  REFLO_REQUIRE(Positive(fuse_max_position_sigma), "tracking.fuse_max_position_sigma", "> 0 m",
                fuse_max_position_sigma);
  REFLO_REQUIRE(Positive(fuse_max_heading_sigma), "tracking.fuse_max_heading_sigma", "> 0 rad",
                fuse_max_heading_sigma);
  REFLO_REQUIRE(Positive(fuse_max_innovation), "tracking.fuse_max_innovation", "> 0", fuse_max_innovation);
  REFLO_REQUIRE(Positive(fuse_max_residual), "tracking.fuse_max_residual", "> 0 sigma", fuse_max_residual);
  return Status::Ok();
}

Status SolveOptions::Validate() const {
  if (method != SolveMethod::kSvd && method != SolveMethod::kSvdGaussNewton) {
    return Status::InvalidInput("option solve.method is not a known method");
  }
  return Status::Ok();
}

Status LocalizerOptions::Validate() const {
  const Status parts[] = {extraction.Validate(), init.Validate(),   motion.Validate(), matching.Validate(),
                          solve.Validate(),      refinement.Validate(), status.Validate(), tracking.Validate()};
  for (const Status& s : parts) {
    if (!s.ok()) return s;
  }
  return Status::Ok();
}

const char* ToString(AssociationMethod m) {
  return m == AssociationMethod::kPaperWeight ? "paper_weight" : "gated_nearest_neighbour";
}
const char* ToString(PredictionSource p) { return p == PredictionSource::kOdometry ? "odometry" : "pose_history"; }
const char* ToString(DeskewMode d) { return d == DeskewMode::kOff ? "off" : "per_beam"; }
const char* ToString(SolveMethod s) { return s == SolveMethod::kSvd ? "svd" : "svd_gauss_newton"; }

}  // namespace reflo
