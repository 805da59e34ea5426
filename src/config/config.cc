// The --config file (config.h): one table binds every section.key to its
// field; parsing, error messages and the dump all walk that table.
#include "reflo/config/config.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <vector>

#include "reflo/common/format.h"
#include "reflo/config/localizer_config.h"

namespace reflo {
namespace {

// One option: its section and key, and how to read / write it.
struct Field {
  std::string section;
  std::string key;
  // Sets the field from its YAML value; returns an error message ("" on success).
  std::function<std::string(const YAML::Node&)> set;
  std::function<std::string()> get;
  // What a value looks like, for `reflo config-keys` (calib/README.md).
  std::string type;
};


std::string FormatDouble(double v) { return FormatShortest(v); }

std::string ParseDouble(const std::string& text, double* out) {
  try {
    size_t used = 0;
    const double v = std::stod(text, &used);
    if (used != text.size()) return "expected a number, got '" + text + "'";
    if (!std::isfinite(v)) return "expected a finite number, got '" + text + "'";
    *out = v;
    return "";
  } catch (...) {
    return "expected a number, got '" + text + "'";
  }
}

// A scalar-only setter from a text parser.
std::function<std::string(const YAML::Node&)> Scalar(std::function<std::string(const std::string&)> parse) {
  return [parse](const YAML::Node& node) -> std::string {
    if (!node.IsScalar()) return "expected a single value";
    return parse(node.Scalar());
  };
}

Field D(const std::string& s, const std::string& k, double* p) {
  return Field{s, k, Scalar([p](const std::string& t) { return ParseDouble(t, p); }),
               [p] { return FormatDouble(*p); }, "number"};
}

// Decimal, or hex with 0x (CAN IDs); within [lo, hi].
std::string ParseInteger(const std::string& text, long lo, long hi, long* out) {
  const bool hex = text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X');
  // std::stol would take a second prefix ("0x0x5") or a sign after it.
  if (hex && text.find_first_not_of("0123456789abcdefABCDEF", 2) != std::string::npos) {
    return "expected an integer, got '" + text + "'";
  }
  try {
    size_t used = 0;
    const long v = std::stol(hex ? text.substr(2) : text, &used, hex ? 16 : 10);
    if (used != text.size() - (hex ? 2 : 0) || v < lo || v > hi)
      return "expected an integer, got '" + text + "'";
    *out = v;
    return "";
  } catch (...) {
    return "expected an integer, got '" + text + "'";
  }
}

Field I(const std::string& s, const std::string& k, int* p) {
  Field f{s, k, Scalar([p](const std::string& t) {
                 long v = 0;
                 const std::string e = ParseInteger(t, -1000000000L, 1000000000L, &v);
                 if (e.empty()) *p = static_cast<int>(v);
                 return e;
               }),
               [p] { return std::to_string(*p); }, "integer"};
  return f;
}

// An 11-bit standard CAN ID (reflo sends and reads no extended IDs).
Field Id(const std::string& s, const std::string& k, uint32_t* p) {
  Field f{s, k, Scalar([p](const std::string& t) {
                 long v = 0;
                 if (!ParseInteger(t, 0, can::kMaxStandardId, &v).empty()) {
                   return "expected an 11-bit CAN ID (0..0x7FF), got '" + t + "'";
                 }
                 *p = static_cast<uint32_t>(v);
                 return std::string();
               }),
               [p] {
                 char buf[16];
                 std::snprintf(buf, sizeof(buf), "0x%X", *p);
                 return std::string(buf);
               }, "CAN ID (0..0x7FF)"};
  return f;
}

Field B(const std::string& s, const std::string& k, bool* p) {
  Field f{s, k, Scalar([p](const std::string& t) -> std::string {
                 if (t == "true" || t == "yes" || t == "on") {
                   *p = true;
                 } else if (t == "false" || t == "no" || t == "off") {
                   *p = false;
                 } else {
                   return "expected true or false, got '" + t + "'";
                 }
                 return "";
               }),
               [p] { return std::string(*p ? "true" : "false"); }, "true / false"};
  return f;
}

// A non-empty list of numbers, written [a, b, c].
Field DoubleList(const std::string& s, const std::string& k, std::vector<double>* p) {
  Field f;
  f.section = s;
  f.key = k;
  f.type = "list of numbers";
  f.set = [p](const YAML::Node& node) -> std::string {
    if (!node.IsSequence()) return "expected a list of numbers, e.g. [5, 2, 1]";
    std::vector<double> values;
    for (const YAML::Node& item : node) {
      if (!item.IsScalar()) return "expected a list of numbers, e.g. [5, 2, 1]";
      double v = 0.0;
      const std::string e = ParseDouble(item.Scalar(), &v);
      if (!e.empty()) return e;
      values.push_back(v);
    }
    *p = std::move(values);
    return "";
  };
  f.get = [p] {
    std::string out = "[";
    for (size_t i = 0; i < p->size(); ++i) out += (i ? ", " : "") + FormatDouble((*p)[i]);
    return out + "]";
  };
  return f;
}

template <typename E>
Field EnumField(const std::string& section, const std::string& key, E* p,
                std::vector<std::pair<std::string, E>> names) {
  Field f;
  f.section = section;
  f.key = key;
  for (const auto& [name, value] : names) f.type += (f.type.empty() ? "" : " | ") + name;
  f.set = Scalar([p, names](const std::string& text) -> std::string {
    std::string list;
    for (const auto& [name, value] : names) {
      if (name == text) {
        *p = value;
        return "";
      }
      list += (list.empty() ? "" : "|") + name;
    }
    return "expected one of " + list + ", got '" + text + "'";
  });
  f.get = [p, names]() -> std::string {
    for (const auto& [name, value] : names) {
      if (value == *p) return name;
    }
    return "?";
  };
  return f;
}

// The localizer's sections.
void LocalizerFields(LocalizerOptions* o, std::vector<Field>* fields) {
  ExtractorOptions& e = o->extraction;
  InitOptions& in = o->init;
  MotionOptions& mo = o->motion;
  MatchOptions& ma = o->matching;
  GaussNewtonOptions& gn = o->refinement;
  StatusOptions& st = o->status;
  TrackingOptions& tr = o->tracking;
  std::vector<Field> table = {
      D("extraction", "min_range", &e.min_range),
      D("extraction", "max_range", &e.max_range),
      D("extraction", "min_intensity", &e.min_intensity),
      D("extraction", "reflector_radius", &e.reflector_radius),
      EnumField<CentreMethod>(
          "extraction", "centre_method", &e.centre_method,
          {{"gaussian", CentreMethod::kGaussian}, {"circle_fit", CentreMethod::kCircleFit}}),
      I("extraction", "circle_iterations", &e.circle_iterations),
      D("extraction", "range_sigma", &e.range_sigma),
      D("extraction", "range_gate_sigmas", &e.range_gate_sigmas),
      D("extraction", "valley_ratio", &e.valley_ratio),
      D("extraction", "max_extra_beams", &e.max_extra_beams),
      D("extraction", "min_width_fraction", &e.min_width_fraction),
      I("extraction", "min_shape_points", &e.min_shape_points),
      D("extraction", "max_fit_rms", &e.max_fit_rms),
      D("extraction", "edge_range_margin", &e.edge_range_margin),
      I("extraction", "max_edge_beams", &e.max_edge_beams),
      D("extraction", "min_angle_increment", &e.min_angle_increment),
      D("extraction", "max_angle_increment", &e.max_angle_increment),
      I("extraction", "max_detections", &e.max_detections),
      EnumField<ScannerProfile>("extraction", "profile", &e.profile,
                                {{"none", ScannerProfile::kNone},
                                 {"r2000", ScannerProfile::kR2000},
                                 {"ust", ScannerProfile::kUst},
                                 {"nav350", ScannerProfile::kNav350},
                                 {"tim", ScannerProfile::kTim},
                                 {"lms", ScannerProfile::kLms}}),
      D("extraction", "auto_quantile", &e.auto_threshold.quantile),
      D("extraction", "auto_factor", &e.auto_threshold.factor),
      D("extraction", "auto_memory_scans", &e.auto_threshold.memory_scans),
      D("extraction", "auto_min_returns", &e.auto_threshold.min_returns),
      D("extraction", "auto_tail_fraction", &e.auto_threshold.tail_fraction),

      D("init", "pair_distance_tolerance", &in.pair_distance_tolerance),
      D("init", "angle_tolerance", &in.angle_tolerance),
      D("init", "min_angle", &in.min_angle),
      D("init", "max_angle", &in.max_angle),
      I("init", "min_reflectors", &in.min_reflectors),
      I("init", "max_base_detections", &in.max_base_detections),
      D("init", "verify_gate", &in.verify_gate),
      D("init", "visible_range", &in.visible_range),
      D("init", "missing_penalty", &in.missing_penalty),
      D("init", "ambiguity_margin", &in.ambiguity_margin),
      D("init", "distinct_translation", &in.distinct_translation),
      D("init", "distinct_rotation", &in.distinct_rotation),
      D("init", "max_pair_distance", &in.max_pair_distance),
      D("init", "max_tentative_rms", &in.max_tentative_rms),
      D("init", "max_tentative_sigma", &in.max_tentative_sigma),

      EnumField<PredictionSource>(
          "motion", "prediction", &mo.prediction,
          {{"pose_history", PredictionSource::kPoseHistory}, {"odometry", PredictionSource::kOdometry}}),
      EnumField<DeskewMode>("motion", "deskew", &mo.deskew,
                            {{"off", DeskewMode::kOff}, {"per_beam", DeskewMode::kPerBeam}}),
      I("motion", "history", &mo.history),
      D("motion", "max_history_gap", &mo.max_history_gap),
      D("motion", "max_speed", &mo.max_speed),
      D("motion", "max_yaw_rate", &mo.max_yaw_rate),
      D("motion", "jump_slack_translation", &mo.jump_slack_translation),
      D("motion", "jump_slack_rotation", &mo.jump_slack_rotation),
      I("motion", "accel_history", &mo.accel_history),
      D("motion", "min_yaw_accel", &mo.min_yaw_accel),
      D("motion", "min_accel", &mo.min_accel),
      D("motion", "accel_significance", &mo.accel_significance),
      D("motion", "accel_horizon", &mo.accel_horizon),
      D("motion", "coast_delay", &mo.coast_delay),
      D("motion", "coast_time_constant", &mo.coast_time_constant),
      D("motion", "sigma_velocity", &mo.sigma_velocity),
      D("motion", "sigma_yaw_rate", &mo.sigma_yaw_rate),
      D("motion", "sigma_accel", &mo.sigma_accel),
      D("motion", "sigma_yaw_accel", &mo.sigma_yaw_accel),
      D("motion", "accel_uncertainty", &mo.accel_uncertainty),
      D("motion", "sigma_odom_velocity", &mo.sigma_odom_velocity),
      D("motion", "sigma_odom_yaw_rate", &mo.sigma_odom_yaw_rate),
      D("motion", "odom_scale_sigma", &mo.odom_scale_sigma),
      D("motion", "odom_yaw_per_metre", &mo.odom_yaw_per_metre),
      D("motion", "odom_yaw_scale_sigma", &mo.odom_yaw_scale_sigma),

      EnumField<AssociationMethod>("matching", "method", &ma.method,
                                   {{"gated_nearest_neighbour", AssociationMethod::kGatedNearestNeighbour},
                                    {"paper_weight", AssociationMethod::kPaperWeight}}),
      D("matching", "d_near", &ma.d_near),
      D("matching", "d_far", &ma.d_far),
      D("matching", "prediction_sigma_xy", &ma.prediction_sigma_xy),
      D("matching", "prediction_sigma_theta", &ma.prediction_sigma_theta),
      D("matching", "range_sigma", &ma.range_sigma),
      D("matching", "gate_sigma", &ma.gate_sigma),
      D("matching", "max_gate", &ma.max_gate),
      D("matching", "paper_range_gate", &ma.paper_range_gate),
      D("matching", "paper_bearing_gate", &ma.paper_bearing_gate),
      D("matching", "paper_weight_gate", &ma.paper_weight_gate),
      I("matching", "min_matched", &ma.min_matched),
      I("matching", "iterations", &ma.iterations),
      D("matching", "grid_cell", &ma.grid_cell),
      D("matching", "outlier_residual", &ma.outlier_residual),
      I("matching", "max_outliers", &ma.max_outliers),

      EnumField<SolveMethod>(
          "solve", "method", &o->solve.method,
          {{"svd", SolveMethod::kSvd}, {"svd_gauss_newton", SolveMethod::kSvdGaussNewton}}),

      I("refinement", "max_iterations", &gn.max_iterations),
      D("refinement", "sigma_range", &gn.sigma_range),
      D("refinement", "sigma_bearing", &gn.sigma_bearing),
      D("refinement", "huber_delta", &gn.huber_delta),
      D("refinement", "step_tolerance", &gn.step_tolerance),

      D("status", "excellent_rms", &st.excellent_rms),
      D("status", "good_rms", &st.good_rms),
      D("status", "normal_rms", &st.normal_rms),
      I("status", "max_consecutive_failures", &st.max_consecutive_failures),
      D("status", "max_position_sigma", &st.max_position_sigma),

      B("tracking", "relocalize", &tr.relocalize),
      D("tracking", "reloc_radius", &tr.reloc_radius),
      D("tracking", "reloc_radius_growth", &tr.reloc_radius_growth),
      D("tracking", "reloc_max_radius", &tr.reloc_max_radius),
      D("tracking", "dead_reckoning_max_sigma", &tr.dead_reckoning_max_sigma),
      I("tracking", "window_scans", &tr.window_scans),
      B("tracking", "fuse_weak", &tr.fuse_weak),
      I("tracking", "fuse_min_matched", &tr.fuse_min_matched),
      D("tracking", "fuse_max_prior_sigma", &tr.fuse_max_prior_sigma),
      D("tracking", "fuse_max_position_sigma", &tr.fuse_max_position_sigma),
      D("tracking", "fuse_max_heading_sigma", &tr.fuse_max_heading_sigma),
      D("tracking", "fuse_max_innovation", &tr.fuse_max_innovation),
      D("tracking", "fuse_max_residual", &tr.fuse_max_residual),
  };
  for (Field& f : table) fields->push_back(std::move(f));
}

// The CAN frame options (the sinks come from flags).
void CanFields(can::CanOutputOptions* o, std::vector<Field>* fields) {
  can::SorlaFrameOptions& s = o->sorla;
  can::ExtensionFrameOptions& x = o->extensions;
  can::InputFrameOptions& in = o->input;
  std::vector<Field> table = {
      I("can", "output_mode", &s.output_mode),
      I("can", "device_id", &s.device_id),
      I("can", "settings_byte", &s.settings_byte),
      EnumField<can::HeadingFormat>("can", "heading_format", &s.heading_format,
                                    {{"four_bytes", can::HeadingFormat::kFourBytes},
                                     {"eight_bytes", can::HeadingFormat::kEightBytesWithCounter}}),
      EnumField<can::UnmatchedPosePolicy>("can", "unmatched_pose", &s.unmatched_pose,
                                          {{"prediction", can::UnmatchedPosePolicy::kSendPrediction},
                                           {"hold_last_good", can::UnmatchedPosePolicy::kHoldLastGood}}),
      D("can", "reopen_initial_backoff", &o->socketcan_initial_backoff_s),
      D("can", "reopen_max_backoff", &o->socketcan_max_backoff_s),

      B("can_extensions", "quality", &x.quality.enabled),
      Id("can_extensions", "quality_id", &x.quality.id),
      B("can_extensions", "velocity", &x.velocity.enabled),
      Id("can_extensions", "velocity_id", &x.velocity.id),
      B("can_extensions", "covariance", &x.covariance.enabled),
      Id("can_extensions", "covariance_id", &x.covariance.id),
      B("can_extensions", "timestamp", &x.timestamp.enabled),
      Id("can_extensions", "timestamp_id", &x.timestamp.id),

      B("can_input", "enabled", &in.enabled),
      Id("can_input", "set_pose_id", &in.set_pose_id),
      Id("can_input", "command_id", &in.command_id),
      Id("can_input", "odometry_id", &in.odometry_id),
      D("can_input", "max_speed", &in.max_speed),
      D("can_input", "max_yaw_rate", &in.max_yaw_rate),
  };
  for (Field& f : table) fields->push_back(std::move(f));
}

// The offline refinement's sections.
void RefineFields(refine::RefineOptions* r, refine::FrontEndOptions* k, std::vector<Field>* fields) {
  std::vector<Field> table = {
      EnumField<refine::ResidualType>("refine", "residual", &r->residual,
                                      {{"centre", refine::ResidualType::kCentre},
                                       {"raw_beams", refine::ResidualType::kRawBeams}}),
      D("refine", "beam_range_sigma", &r->beam_range_sigma),
      D("refine", "max_incidence", &r->max_incidence),
      D("refine", "beam_exit_width", &r->beam_exit_width),
      D("refine", "beam_divergence", &r->beam_divergence),
      D("refine", "max_beam_range", &r->max_beam_range),
      B("refine", "centre_bearing", &r->centre_bearing),
      EnumField<refine::RadiusMode>("refine", "radius", &r->radius_mode,
                                    {{"held", refine::RadiusMode::kHeld},
                                     {"per_map", refine::RadiusMode::kPerMap},
                                     {"per_reflector", refine::RadiusMode::kPerReflector}}),
      D("refine", "radius_sigma", &r->radius_sigma),
      D("refine", "range_sigma", &r->range_sigma),
      D("refine", "bearing_sigma", &r->bearing_sigma),
      EnumField<refine::NoiseScaling>("refine", "noise_scaling", &r->noise_scaling,
                                      {{"fixed", refine::NoiseScaling::kFixed},
                                       {"from_residuals", refine::NoiseScaling::kFromResiduals}}),
      D("refine", "lateral_sigma", &r->lateral_sigma),
      D("refine", "max_motion_gap", &r->max_motion_gap),
      D("refine", "accel_sigma", &r->accel_sigma),
      D("refine", "yaw_accel_sigma", &r->yaw_accel_sigma),
      D("refine", "odometry_translation_sigma_min", &r->odometry_translation_sigma_min),
      D("refine", "odometry_translation_sigma_per_m", &r->odometry_translation_sigma_per_m),
      D("refine", "odometry_rotation_sigma_min", &r->odometry_rotation_sigma_min),
      D("refine", "odometry_rotation_sigma_per_m", &r->odometry_rotation_sigma_per_m),
      D("refine", "map_sigma", &r->map_sigma),
      D("refine", "min_fixed_separation", &r->min_fixed_separation),
      D("refine", "drawing_sigma_xy", &r->drawing_sigma_xy),
      D("refine", "drawing_sigma_yaw", &r->drawing_sigma_yaw),
      DoubleList("refine", "loss_scales", &r->loss_scales),
      I("refine", "max_rounds", &r->max_rounds),
      D("refine", "association_change_tolerance", &r->association_change_tolerance),
      D("refine", "association_chi2", &r->association_chi2),
      D("refine", "outlier_threshold", &r->outlier_threshold),
      D("refine", "min_distance_for_yaw", &r->min_distance_for_yaw),
      D("refine", "min_turn_for_x", &r->min_turn_for_x),
      D("refine", "max_mount_sigma_xy", &r->max_mount_sigma_xy),
      D("refine", "max_mount_sigma_yaw", &r->max_mount_sigma_yaw),
      I("refine", "min_observations", &r->min_observations),
      D("refine", "max_reflector_sigma", &r->max_reflector_sigma),
      EnumField<refine::NewReflectorPolicy>(
          "refine", "new_reflectors", &r->new_reflectors,
          {{"report", refine::NewReflectorPolicy::kReport}, {"add", refine::NewReflectorPolicy::kAdd}}),
      D("refine", "new_reflector_min_distance", &r->new_reflector_min_distance),
      D("refine", "new_reflector_cluster_radius", &r->new_reflector_cluster_radius),
      I("refine", "new_reflector_min_detections", &r->new_reflector_min_detections),
      EnumField<refine::SparseLibrary>("refine", "sparse_library", &r->sparse_library,
                                       {{"eigen_sparse", refine::SparseLibrary::kEigenSparse},
                                        {"suite_sparse", refine::SparseLibrary::kSuiteSparse}}),
      I("refine", "max_iterations", &r->max_iterations),
      I("refine", "max_intermediate_iterations", &r->max_intermediate_iterations),
      D("refine", "function_tolerance", &r->function_tolerance),
      I("refine", "num_threads", &r->num_threads),

      D("refine_keyframes", "keyframe_distance", &k->keyframe_distance),
      I("refine_keyframes", "min_reflector_keyframes", &k->min_reflector_keyframes),
      I("refine_keyframes", "sparse_view_matched", &k->sparse_view_matched),
      D("refine_keyframes", "min_keyframe_distance", &k->min_keyframe_distance),
      D("refine_keyframes", "keyframe_angle", &k->keyframe_angle),
      D("refine_keyframes", "turn_rate", &k->turn_rate),
      I("refine_keyframes", "min_matched", &k->min_matched),
      D("refine_keyframes", "velocity_window", &k->velocity_window),
      D("refine_keyframes", "odometry_max_gap", &k->odometry_max_gap),
  };
  for (Field& f : table) fields->push_back(std::move(f));
}

// `reflo survey`: SurveyOptions and its front end's SlamOptions in one
// section (their field names do not overlap).
void SurveyFields(survey::SurveyOptions* o, std::vector<Field>* fields) {
  survey::SlamOptions& sl = o->slam;
  std::vector<Field> table = {
      I("survey", "min_sightings", &sl.min_sightings),
      D("survey", "min_baseline", &sl.min_baseline),
      I("survey", "bootstrap_landmarks", &sl.bootstrap_landmarks),
      D("survey", "candidate_gate", &sl.candidate_gate),
      D("survey", "max_candidate_drift", &sl.max_candidate_drift),
      D("survey", "max_candidate_spread", &sl.max_candidate_spread),
      D("survey", "limit_growth_per_m", &sl.limit_growth_per_m),
      D("survey", "moving_distance", &sl.moving_distance),
      D("survey", "candidate_timeout", &sl.candidate_timeout),
      D("survey", "max_residual", &sl.max_residual),
      D("survey", "vanish_max_range", &sl.vanish_max_range),
      D("survey", "pass_margin", &sl.pass_margin),
      I("survey", "vanish_scans", &sl.vanish_scans),
      D("survey", "suspect_distance", &sl.suspect_distance),
      D("survey", "closure_radius", &sl.closure_radius),
      I("survey", "closure_min_inliers", &sl.closure_min_inliers),
      D("survey", "closure_min_shift", &sl.closure_min_shift),
      D("survey", "merge_distance", &sl.merge_distance),
      D("survey", "anchor_pair_tolerance", &o->anchor_pair_tolerance),
      D("survey", "anchor_gate", &o->anchor_gate),
      D("survey", "anchor_max_rms", &o->anchor_max_rms),
      D("survey", "drawing_pair_tolerance", &o->drawing_pair_tolerance),
      D("survey", "drawing_tolerance", &o->drawing_tolerance),
      I("survey", "min_landmarks", &o->min_landmarks),
  };
  for (Field& f : table) fields->push_back(std::move(f));
}

// The table of every option, bound to *c.
std::vector<Field> Fields(Config* c) {
  std::vector<Field> fields;
  LocalizerFields(&c->localizer, &fields);
  CanFields(&c->can, &fields);
  RefineFields(&c->refine, &c->refine_keyframes, &fields);
  SurveyFields(&c->survey, &fields);
  return fields;
}

const char* kSections =
    "extraction, init, motion, matching, solve, refinement, status, can, can_extensions, can_input, refine, "
    "refine_keyframes, survey";

Status Error(const std::string& source, const YAML::Mark& mark, const std::string& what) {
  const long line = mark.line >= 0 ? mark.line + 1 : 0;
  return Status::InvalidInput(Where(source, line) + ": " + what);
}

// Each struct's own check, the first failure returned with the section it
// concerns ("" for the localizer, whose messages name section.key). The CAN
// sinks are not configured here, so only the frame options are checked.
Status ValidateAll(const Config& c, std::string* section) {
  const auto in = [section](const char* name, Status s) {
    *section = name;
    return s;
  };
  if (Status s = c.localizer.Validate(); !s.ok()) return in("", s);
  if (Status s = c.can.sorla.Validate(); !s.ok()) return in("can", s);
  if (!(c.can.socketcan_initial_backoff_s > 0.0 &&
        c.can.socketcan_max_backoff_s >= c.can.socketcan_initial_backoff_s)) {
    return in("can", Status::InvalidInput("reopen_initial_backoff must be > 0 and <= reopen_max_backoff"));
  }
  if (Status s = c.can.extensions.Validate(); !s.ok()) return in("can_extensions", s);
  if (c.can.input.enabled) {
    if (Status s = c.can.input.Validate(); !s.ok()) return in("can_input", s);
  }
  if (Status s = c.refine.Validate(); !s.ok()) return in("refine", s);
  if (Status s = c.refine_keyframes.Validate(); !s.ok()) return in("refine_keyframes", s);
  if (Status s = c.survey.Validate(); !s.ok()) return in("survey", s);
  return Status::Ok();
}

std::string Dump(const std::vector<Field>& fields, const std::string& header) {
  std::string out = header;
  std::string section;
  for (const Field& f : fields) {
    if (f.section != section) {
      section = f.section;
      out += section + ":\n";
    }
    out += "  " + f.key + ": " + f.get() + "\n";
  }
  return out;
}

}  // namespace

StatusOr<Config> ParseConfig(const std::string& yaml, const std::string& source, const Config& defaults) {
  Config config = defaults;
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    return Error(source, e.mark, "not valid YAML: " + e.msg);
  }
  std::map<std::string, long> line_of;  // "section.key" -> line, for Validate() messages
  if (!root.IsNull()) {
    if (!root.IsMap())
      return Error(source, root.Mark(), "expected a mapping of sections (extraction, init, ...)");
    std::vector<Field> fields = Fields(&config);
    try {
      for (const auto& section : root) {
        const std::string name = section.first.Scalar();
        bool known_section = false;
        for (const Field& f : fields) known_section = known_section || f.section == name;
        if (!known_section) {
          return Error(source, section.first.Mark(), "unknown section '" + name + "' (" + kSections + ")");
        }
        if (section.second.IsNull()) continue;
        if (!section.second.IsMap()) {
          return Error(source, section.second.Mark(), "section '" + name + "' must be a mapping");
        }
        for (const auto& kv : section.second) {
          const std::string key = kv.first.Scalar();
          Field* field = nullptr;
          for (Field& f : fields) {
            if (f.section == name && f.key == key) field = &f;
          }
          if (!field) return Error(source, kv.first.Mark(), "unknown key '" + name + "." + key + "'");
          const std::string message = field->set(kv.second);
          if (!message.empty())
            return Error(source, kv.second.Mark(), "key '" + name + "." + key + "': " + message);
          line_of[name + "." + key] = kv.first.Mark().line + 1;
        }
      }
    } catch (const YAML::Exception& e) {
      return Error(source, e.mark, e.msg);
    }
  }
  std::string section;
  Status s = ValidateAll(config, &section);
  if (!s.ok()) {
    const std::string what = section.empty() ? s.message() : section + ": " + s.message();
    // Point at the line of the key the message names, when the file set it:
    // a full "section.key" match first, else the longest key of the failing
    // section whose name the message contains.
    std::string best;
    for (int pass = 0; pass < 2 && best.empty(); ++pass) {
      for (const auto& [key, line] : line_of) {
        const size_t dot = key.find('.');
        if (pass == 1 && key.compare(0, dot, section) != 0) continue;
        const std::string name = pass == 0 ? key : key.substr(dot + 1);
        if (s.message().find(name) != std::string::npos && key.size() > best.size()) best = key;
      }
    }
    if (!best.empty())
      return Status::InvalidInput(Where(source, line_of[best]) + ": key '" + best + "': " + what);
    return Status::InvalidInput(source + ": " + what);
  }
  return config;
}

StatusOr<Config> LoadConfig(const std::string& path, const Config& defaults) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::NotFound(path + ": cannot open the config file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return Status::InvalidInput(path + ": cannot read the config file");
  return ParseConfig(text.str(), path, defaults);
}

std::vector<ConfigKey> ListConfigKeys() {
  Config defaults;
  std::vector<ConfigKey> keys;
  for (const Field& f : Fields(&defaults)) keys.push_back(ConfigKey{f.section, f.key, f.type, f.get()});
  return keys;
}

std::string DumpConfig(const Config& config) {
  Config copy = config;
  return Dump(Fields(&copy), "# reflo-config 1 (effective options; SI units: m, rad, s)\n");
}

StatusOr<LocalizerOptions> ParseLocalizerConfig(const std::string& yaml, const std::string& source,
                                                const LocalizerOptions& defaults) {
  Config c;
  c.localizer = defaults;
  StatusOr<Config> parsed = ParseConfig(yaml, source, c);
  if (!parsed.ok()) return parsed.status();
  return parsed->localizer;
}

StatusOr<LocalizerOptions> LoadLocalizerConfig(const std::string& path, const LocalizerOptions& defaults) {
  Config c;
  c.localizer = defaults;
  StatusOr<Config> loaded = LoadConfig(path, c);
  if (!loaded.ok()) return loaded.status();
  return loaded->localizer;
}

std::string DumpLocalizerConfig(const LocalizerOptions& options) {
  LocalizerOptions copy = options;
  std::vector<Field> fields;
  LocalizerFields(&copy, &fields);
  return Dump(fields, "# reflo-config 1 (effective localizer options; SI units: m, rad, s)\n");
}

}  // namespace reflo
