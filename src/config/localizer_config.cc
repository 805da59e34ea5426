#include "reflo/config/localizer_config.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace reflo {
namespace {

// One option: its section and key, and how to read / write it as text.
struct Field {
  std::string section;
  std::string key;
  // Sets the field from a scalar; returns an error message ("" on success).
  std::function<std::string(const std::string&)> set;
  std::function<std::string()> get;
};

std::string FormatDouble(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

std::function<std::string(const std::string&)> SetDouble(double* p) {
  return [p](const std::string& text) -> std::string {
    try {
      size_t used = 0;
      const double v = std::stod(text, &used);
      if (used != text.size()) return "expected a number, got '" + text + "'";
      if (!std::isfinite(v)) return "expected a finite number, got '" + text + "'";
      *p = v;
      return "";
    } catch (...) {
      return "expected a number, got '" + text + "'";
    }
  };
}

std::function<std::string(const std::string&)> SetInt(int* p) {
  return [p](const std::string& text) -> std::string {
    try {
      size_t used = 0;
      const long v = std::stol(text, &used, 10);
      if (used != text.size() || v < -1000000000L || v > 1000000000L) return "expected an integer, got '" + text + "'";
      *p = static_cast<int>(v);
      return "";
    } catch (...) {
      return "expected an integer, got '" + text + "'";
    }
  };
}

template <typename E>
Field EnumField(const std::string& section, const std::string& key, E* p,
                std::vector<std::pair<std::string, E>> names) {
  Field f;
  f.section = section;
  f.key = key;
  f.set = [p, names](const std::string& text) -> std::string {
    std::string list;
    for (const auto& [name, value] : names) {
      if (name == text) {
        *p = value;
        return "";
      }
      list += (list.empty() ? "" : "|") + name;
    }
    return "expected one of " + list + ", got '" + text + "'";
  };
  f.get = [p, names]() -> std::string {
    for (const auto& [name, value] : names) {
      if (value == *p) return name;
    }
    return "?";
  };
  return f;
}

Field D(const std::string& s, const std::string& k, double* p) {
  return Field{s, k, SetDouble(p), [p] { return FormatDouble(*p); }};
}
Field I(const std::string& s, const std::string& k, int* p) {
  return Field{s, k, SetInt(p), [p] { return std::to_string(*p); }};
}

// The table of every option, bound to *o.
std::vector<Field> Fields(LocalizerOptions* o) {
  ExtractorOptions& e = o->extraction;
  InitOptions& in = o->init;
  MotionOptions& mo = o->motion;
  MatchOptions& ma = o->matching;
  GaussNewtonOptions& gn = o->refinement;
  StatusOptions& st = o->status;
  return {
      D("extraction", "min_range", &e.min_range),
      D("extraction", "max_range", &e.max_range),
      D("extraction", "min_intensity", &e.min_intensity),
      D("extraction", "reflector_radius", &e.reflector_radius),
      EnumField<CentreMethod>("extraction", "centre_method", &e.centre_method,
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

      EnumField<PredictionSource>("motion", "prediction", &mo.prediction,
                                  {{"pose_history", PredictionSource::kPoseHistory},
                                   {"odometry", PredictionSource::kOdometry}}),
      EnumField<DeskewMode>("motion", "deskew", &mo.deskew,
                            {{"off", DeskewMode::kOff}, {"per_beam", DeskewMode::kPerBeam}}),
      I("motion", "history", &mo.history),
      D("motion", "max_history_gap", &mo.max_history_gap),
      D("motion", "max_speed", &mo.max_speed),
      D("motion", "max_yaw_rate", &mo.max_yaw_rate),
      D("motion", "jump_slack_translation", &mo.jump_slack_translation),
      D("motion", "jump_slack_rotation", &mo.jump_slack_rotation),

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

      EnumField<SolveMethod>("solve", "method", &o->solve.method,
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
  };
}

Status Error(const std::string& source, const YAML::Mark& mark, const std::string& what) {
  const long line = mark.line >= 0 ? mark.line + 1 : 0;
  return Status::InvalidInput(Where(source, line) + ": " + what);
}

}  // namespace

StatusOr<LocalizerOptions> ParseLocalizerConfig(const std::string& yaml, const std::string& source,
                                                const LocalizerOptions& defaults) {
  LocalizerOptions options = defaults;
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    return Error(source, e.mark, "not valid YAML: " + e.msg);
  }
  if (root.IsNull()) {
    Status s = options.Validate();
    if (!s.ok()) return Status::InvalidInput(source + ": " + s.message());
    return options;
  }
  if (!root.IsMap()) return Error(source, root.Mark(), "expected a mapping of sections (extraction, init, ...)");
  std::vector<Field> fields = Fields(&options);
  std::map<std::string, long> line_of;  // "section.key" -> line, for Validate() messages
  try {
    for (const auto& section : root) {
      const std::string name = section.first.Scalar();
      bool known_section = false;
      for (const Field& f : fields) known_section = known_section || f.section == name;
      if (!known_section) {
        return Error(source, section.first.Mark(),
                     "unknown section '" + name + "' (extraction, init, motion, matching, solve, refinement, status)");
      }
      if (section.second.IsNull()) continue;
      if (!section.second.IsMap()) return Error(source, section.second.Mark(), "section '" + name + "' must be a mapping");
      for (const auto& kv : section.second) {
        const std::string key = kv.first.Scalar();
        Field* field = nullptr;
        for (Field& f : fields) {
          if (f.section == name && f.key == key) field = &f;
        }
        if (!field) return Error(source, kv.first.Mark(), "unknown key '" + name + "." + key + "'");
        if (!kv.second.IsScalar()) {
          return Error(source, kv.second.Mark(), "key '" + name + "." + key + "': expected a single value");
        }
        const std::string message = field->set(kv.second.Scalar());
        if (!message.empty()) return Error(source, kv.second.Mark(), "key '" + name + "." + key + "': " + message);
        line_of[name + "." + key] = kv.first.Mark().line + 1;
      }
    }
  } catch (const YAML::Exception& e) {
    return Error(source, e.mark, e.msg);
  }
  Status s = options.Validate();
  if (!s.ok()) {
    // Validate() names the field; point at its line when the file set it.
    for (const auto& [key, line] : line_of) {
      if (s.message().find(key) != std::string::npos) {
        return Status::InvalidInput(Where(source, line) + ": key '" + key + "': " + s.message());
      }
    }
    return Status::InvalidInput(source + ": " + s.message());
  }
  return options;
}

StatusOr<LocalizerOptions> LoadLocalizerConfig(const std::string& path, const LocalizerOptions& defaults) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::NotFound(path + ": cannot open the config file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return Status::InvalidInput(path + ": cannot read the config file");
  return ParseLocalizerConfig(text.str(), path, defaults);
}

std::string DumpLocalizerConfig(const LocalizerOptions& options) {
  LocalizerOptions copy = options;
  std::vector<Field> fields = Fields(&copy);
  std::string out = "# reflo-config 1 (effective localizer options; SI units: m, rad, s)\n";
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

}  // namespace reflo
