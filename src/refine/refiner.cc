// Orchestration of the offline refinement (refinement-notes.md section 1):
// baseline solve with the input map, annealed rounds of solve + re-associate,
// unmapped-reflector candidates, outlier removal, observability and
// covariance, then the output map and mount.
#include "reflo/refine/refiner.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <unordered_map>

#include "internal.h"

namespace reflo::refine {

using internal::BuildSpec;
using internal::BuiltProblem;
using internal::MapMode;
using internal::State;

const char* ToString(ReflectorState s) {
  switch (s) {
    case ReflectorState::kRefined: return "refined";
    case ReflectorState::kFixed: return "fixed";
    case ReflectorState::kNotSeen: return "not seen";
    case ReflectorState::kWeak: return "weak (kept nominal)";
  }
  return "?";
}

const char* ToString(MountComponentState s) {
  switch (s) {
    case MountComponentState::kEstimated: return "estimated";
    case MountComponentState::kHeldNoExcitation: return "held at prior (no excitation)";
    case MountComponentState::kHeldUnobservable: return "held at prior (unobservable)";
  }
  return "?";
}

namespace {

class ProgressCallback : public ceres::IterationCallback {
 public:
  ProgressCallback(const ProgressFn& fn, std::string label) : fn_(fn), label_(std::move(label)) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (fn_ && (s.iteration % 5 == 0)) {
      char line[160];
      std::snprintf(line, sizeof(line), "%s: iteration %d, cost %.6g", label_.c_str(), s.iteration, s.cost);
      fn_(line);
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const ProgressFn& fn_;
  std::string label_;
};

// The sparse library to use: the configured one if this Ceres has it.
ceres::SparseLinearAlgebraLibraryType SparseLibraryFor(const RefineOptions& options) {
  if (options.sparse_library == SparseLibrary::kSuiteSparse &&
      ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE)) {
    return ceres::SUITE_SPARSE;
  }
  return ceres::EIGEN_SPARSE;
}

// max_iterations: the solve's cap (options.max_iterations for solves that
// must converge, the intermediate cap for rounds that re-association follows).
Status Solve(ceres::Problem* problem, const RefineOptions& options, int max_iterations, const std::string& label,
             const ProgressFn& progress, RoundSummary* round) {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.sparse_linear_algebra_library_type = SparseLibraryFor(options);
  so.max_num_iterations = max_iterations;
  so.function_tolerance = options.function_tolerance;
  so.num_threads = options.num_threads;
  so.logging_type = ceres::SILENT;
  ProgressCallback callback(progress, label);
  so.callbacks.push_back(&callback);
  ceres::Solver::Summary summary;
  ceres::Solve(so, problem, &summary);
  if (!summary.IsSolutionUsable()) {
    return Status::Internal("Ceres could not solve the refinement (" + label + "): " + summary.message);
  }
  if (round != nullptr) {
    round->label = label;
    round->iterations = static_cast<int>(summary.iterations.size());
    round->initial_cost = summary.initial_cost;
    round->final_cost = summary.final_cost;
    round->brief_report = summary.BriefReport();
  }
  if (progress) progress(label + ": " + summary.BriefReport());
  return Status::Ok();
}

double Rms(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double s = 0.0;
  for (double x : v) s += x * x;
  return std::sqrt(s / v.size());
}

// Metric residuals of every associated observation, m: the Cartesian error
// norm of its centre, or with raw beams |range error| of each gated beam.
// Beam errors are clipped at `clip` (m): the two states compared gate and
// associate slightly different beams, and a few mixed pixels must not decide.
std::vector<double> MetricResiduals(const RefineData& data, const RefineOptions& options, const State& state,
                                    bool include_dropped, double clip) {
  std::vector<double> out;
  std::vector<std::pair<int, double>> gated;
  for (size_t i = 0; i < data.observations.size(); ++i) {
    if (state.assoc[i] < 0 || (!include_dropped && state.dropped[i])) continue;
    if (options.residual == ResidualType::kRawBeams) {
      internal::GatedBeams(data, options, state, static_cast<int>(i), state.assoc[i], &gated);
      for (const auto& g : gated) out.push_back(std::min(std::abs(g.second), clip));
      continue;
    }
    double metric = 0.0;
    internal::WhitenedResidual(data, state, static_cast<int>(i), state.assoc[i], &metric);
    out.push_back(metric);
  }
  return out;
}

// Rescales the observation noise so that the whitened RMS per component of
// the inliers is 1 (refinement-notes.md section 3).
void RescaleNoise(const RefineData& data, const RefineOptions& options, State* state) {
  if (options.residual == ResidualType::kRawBeams) {
    // The beams' range noise; the centre's (which still gates association) below.
    double sum = 0.0;
    long count = 0;
    std::vector<std::pair<int, double>> gated;
    for (size_t i = 0; i < data.observations.size(); ++i) {
      if (state->assoc[i] < 0 || state->dropped[i]) continue;
      internal::GatedBeams(data, options, *state, static_cast<int>(i), state->assoc[i], &gated);
      for (const auto& g : gated) {
        const double e = g.second / state->beam_range_sigma;
        if (std::abs(e) > 3.0) continue;
        sum += e * e;
        ++count;
      }
    }
    if (count >= 10) state->beam_range_sigma *= std::clamp(std::sqrt(sum / count / 0.97), 0.2, 5.0);
  }
  double s0 = 0.0, s1 = 0.0;
  int n = 0;
  for (size_t i = 0; i < data.observations.size(); ++i) {
    if (state->assoc[i] < 0 || state->dropped[i]) continue;
    const Eigen::Vector2d e = internal::WhitenedResidual(data, *state, static_cast<int>(i), state->assoc[i]);
    if (e.norm() > 3.0) continue;  // outliers would inflate the scale
    s0 += e.x() * e.x();
    s1 += e.y() * e.y();
    ++n;
  }
  if (n < 10) return;
  // The 3-sigma cut removes ~1 % of a Gaussian's mass; its variance is 0.97 of the full one.
  const double k0 = std::clamp(std::sqrt(s0 / n / 0.97), 0.2, 5.0);
  const double k1 = std::clamp(std::sqrt(s1 / n / 0.97), 0.2, 5.0);
  state->range_sigma *= k0;
  state->bearing_sigma *= k1;
}

// Greedy clustering of unassociated detections far from every mapped reflector.
std::vector<NewReflector> FindNewReflectors(const RefineData& data, const State& state,
                                            const RefineOptions& options, int next_id) {
  struct Cluster {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    std::vector<Eigen::Vector2d> points;
    std::vector<int> keyframes;
    Eigen::Vector2d centre() const { return sum / static_cast<double>(points.size()); }
  };
  std::vector<Cluster> clusters;
  for (size_t i = 0; i < data.observations.size(); ++i) {
    if (state.assoc[i] >= 0) continue;
    const Eigen::Vector2d p = internal::DetectionInMap(data, state, static_cast<int>(i));
    bool near_mapped = false;
    for (const auto& r : state.reflectors) {
      if ((Eigen::Vector2d(r[0], r[1]) - p).norm() < options.new_reflector_min_distance) {
        near_mapped = true;
        break;
      }
    }
    if (near_mapped) continue;
    Cluster* target = nullptr;
    for (auto& c : clusters) {
      if ((c.centre() - p).norm() < options.new_reflector_cluster_radius) {
        target = &c;
        break;
      }
    }
    if (target == nullptr) {
      clusters.emplace_back();
      target = &clusters.back();
    }
    target->sum += p;
    target->points.push_back(p);
    target->keyframes.push_back(data.observations[i].keyframe);
  }
  std::vector<NewReflector> out;
  for (auto& c : clusters) {
    std::sort(c.keyframes.begin(), c.keyframes.end());
    const int distinct = static_cast<int>(std::unique(c.keyframes.begin(), c.keyframes.end()) - c.keyframes.begin());
    if (static_cast<int>(c.points.size()) < options.new_reflector_min_detections || distinct < 3) continue;
    NewReflector r;
    r.position = c.centre();
    r.detections = static_cast<int>(c.points.size());
    double s = 0.0;
    for (const auto& p : c.points) s += (p - r.position).squaredNorm();
    r.spread = std::sqrt(s / c.points.size());
    r.id = next_id++;
    out.push_back(r);
  }
  return out;
}

const char* kComponentName[3] = {"x", "y", "yaw"};

}  // namespace

StatusOr<RefineResult> Refine(const RefineData& data, const ReflectorMap& nominal_map, const Mount& nominal_mount,
                              const std::vector<int>& fixed_ids, const RefineOptions& options,
                              const ProgressFn& progress) {
  Status valid = options.Validate();
  if (!valid.ok()) return valid;
  if (data.keyframes.empty() || data.observations.empty()) {
    return Status::InvalidInput("the logs contain no localized scans with reflector detections: nothing to refine");
  }
  for (const Observation& o : data.observations) {
    if (o.keyframe < 0 || o.keyframe >= static_cast<int>(data.keyframes.size())) {
      return Status::Internal("refine data: observation refers to a missing keyframe");
    }
  }

  State st;
  st.range_sigma = options.range_sigma;
  st.bearing_sigma = options.bearing_sigma;
  for (const Keyframe& k : data.keyframes) st.poses.push_back({k.T_map_vehicle.x, k.T_map_vehicle.y, k.T_map_vehicle.theta});
  std::unordered_map<int, int> index_of;
  for (const Reflector& r : nominal_map.reflectors) {
    index_of[r.id] = static_cast<int>(st.reflectors.size());
    st.reflectors.push_back({r.position.x(), r.position.y()});
    st.nominal.push_back(r.position);
    st.ids.push_back(r.id);
    st.fixed.push_back(0);
  }
  // Gauge: surveyed reflectors (refinement-notes.md section 6).
  for (int id : fixed_ids) {
    const auto it = index_of.find(id);
    if (it == index_of.end()) return Status::InvalidInput("--fixed: reflector " + std::to_string(id) + " is not in the map");
    st.fixed[it->second] = 1;
  }
  const int num_fixed = static_cast<int>(std::count(st.fixed.begin(), st.fixed.end(), 1));
  if (num_fixed == 1) {
    return Status::InvalidInput("--fixed: one reflector fixes only the translation of the map; give at least 2, well apart");
  }
  if (num_fixed >= 2) {
    double spread = 0.0;
    for (size_t a = 0; a < st.fixed.size(); ++a) {
      for (size_t b = a + 1; b < st.fixed.size(); ++b) {
        if (st.fixed[a] && st.fixed[b]) spread = std::max(spread, (st.nominal[a] - st.nominal[b]).norm());
      }
    }
    if (spread < options.min_fixed_separation) {
      return Status::InvalidInput("--fixed: the fixed reflectors are at most " + std::to_string(spread) +
                                  " m apart; they must be at least " + std::to_string(options.min_fixed_separation) +
                                  " m apart to fix the map's rotation");
    }
  }
  if (options.residual == ResidualType::kRawBeams && data.beams.empty()) {
    return Status::InvalidInput(
        "raw-beam residuals need the detections' beams, and the front end kept none (refine.residual: centre "
        "uses the centre estimates)");
  }
  {
    std::vector<double> radii;
    for (const Reflector& r : nominal_map.reflectors) radii.push_back(r.radius);
    internal::InitRadii(options.radius_mode, nominal_map.reflector_radius, radii, &st);
  }
  st.beam_range_sigma = options.beam_range_sigma;
  st.beam_dropped.assign(data.beams.size(), 0);
  st.mount = {nominal_mount.T_vehicle_lidar.x, nominal_mount.T_vehicle_lidar.y, nominal_mount.T_vehicle_lidar.theta};
  st.scales.assign(std::max(data.num_logs, 1), 1.0);
  st.assoc.assign(data.observations.size(), -1);
  st.dropped.assign(data.observations.size(), 0);
  for (size_t i = 0; i < data.observations.size(); ++i) {
    const auto it = index_of.find(data.observations[i].map_id);
    if (data.observations[i].map_id >= 0 && it != index_of.end()) st.assoc[i] = it->second;
  }

  RefineResult result;
  if (options.sparse_library == SparseLibrary::kSuiteSparse && SparseLibraryFor(options) != ceres::SUITE_SPARSE) {
    result.warnings.push_back("this Ceres has no SuiteSparse: factorising with Eigen's sparse Cholesky (slower)");
  }
  // Excitation pre-check: what the drive can tell about the mount.
  double distance = 0.0, turn = 0.0;
  for (size_t k = 1; k < data.keyframes.size(); ++k) {
    const Keyframe& a = data.keyframes[k - 1];
    const Keyframe& b = data.keyframes[k];
    if (a.log != b.log || b.stamp - a.stamp > options.max_motion_gap) continue;
    distance += (b.T_map_vehicle.translation() - a.T_map_vehicle.translation()).norm();
    turn += std::abs(NormalizeAngle(b.T_map_vehicle.theta - a.T_map_vehicle.theta));
  }
  std::array<bool, 3> held{};
  result.mount_state.fill(MountComponentState::kEstimated);
  auto hold = [&](int c, MountComponentState state, const std::string& reason) {
    if (held[c]) return;
    held[c] = true;
    result.mount_state[c] = state;
    result.mount_reason[c] = reason;
  };
  char buf[256];
  if (distance < options.min_distance_for_yaw) {
    std::snprintf(buf, sizeof(buf), "the logs drive only %.2f m (< %.2f m): yaw needs translation", distance,
                  options.min_distance_for_yaw);
    hold(2, MountComponentState::kHeldNoExcitation, buf);
  }
  if (turn < options.min_turn_for_x) {
    std::snprintf(buf, sizeof(buf), "the logs turn only %.1f deg in total (< %.1f deg): x and y need turns",
                  RadToDeg(turn), RadToDeg(options.min_turn_for_x));
    hold(0, MountComponentState::kHeldNoExcitation, buf);
    hold(1, MountComponentState::kHeldNoExcitation, buf);
  }
  if (!data.has_odometry) {
    hold(1, MountComponentState::kHeldNoExcitation,
         "no wheel odometry (--odom): every point on the fixed axle moves without sideways velocity, so scans "
         "alone cannot determine y");
  }

  // Baseline: the input map and mount, only the poses solved.
  State base;
  {
    base = st;
    BuildSpec spec;
    spec.loss_scale = options.loss_scales.back();
    spec.map_mode = MapMode::kConstant;
    BuiltProblem built = internal::BuildProblem(data, options, spec, &base);
    if (built.observations == 0) {
      return Status::InvalidInput("no detection of the logs is associated with a map reflector: nothing to refine");
    }
    Status s = Solve(built.problem.get(), options, options.max_iterations, "baseline (input map and mount)",
                     progress, nullptr);
    if (!s.ok()) return s;
  }

  // Annealed rounds of solve + re-association.
  for (int round = 0; round < options.max_rounds; ++round) {
    RoundSummary summary;
    summary.loss_scale = options.loss_scales[std::min<size_t>(round, options.loss_scales.size() - 1)];
    BuildSpec spec;
    spec.loss_scale = summary.loss_scale;
    spec.mount_held = held;
    BuiltProblem built = internal::BuildProblem(data, options, spec, &st);
    summary.observations = built.observations;
    if (built.observations == 0) return Status::InvalidInput("no associated observations are left to refine");
    const int cap = options.max_intermediate_iterations > 0
                        ? std::min(options.max_intermediate_iterations, options.max_iterations)
                        : options.max_iterations;
    Status s = Solve(built.problem.get(), options, cap, "round " + std::to_string(round + 1), progress, &summary);
    if (!s.ok()) return s;
    if (round == 0 && options.noise_scaling == NoiseScaling::kFromResiduals) RescaleNoise(data, options, &st);
    const double gate = std::max(options.association_chi2, 4.0 * summary.loss_scale * summary.loss_scale);
    summary.associations_changed = internal::Reassociate(data, options, gate, &st);
    result.rounds.push_back(summary);
    if (progress) {
      progress("round " + std::to_string(round + 1) + ": " + std::to_string(summary.associations_changed) +
               " associations changed");
    }
    const bool last_scale = round + 1 >= static_cast<int>(options.loss_scales.size());
    if (last_scale && summary.associations_changed <=
                          options.association_change_tolerance * static_cast<double>(data.observations.size())) {
      break;
    }
  }

  // Unmapped reflectors.
  int next_id = 1;
  for (int id : st.ids) next_id = std::max(next_id, id + 1);
  result.new_reflectors = FindNewReflectors(data, st, options, next_id);
  const int num_mapped = static_cast<int>(st.reflectors.size());
  if (options.new_reflectors == NewReflectorPolicy::kAdd && !result.new_reflectors.empty()) {
    for (const NewReflector& r : result.new_reflectors) {
      st.reflectors.push_back({r.position.x(), r.position.y()});
      st.nominal.push_back(r.position);
      st.ids.push_back(r.id);
      st.fixed.push_back(0);
      if (options.radius_mode == RadiusMode::kPerMap) {
        st.radius_of.push_back(0);
      } else {
        st.radius_of.push_back(static_cast<int>(st.radii.size()));
        st.radii.push_back(nominal_map.reflector_radius);
        st.radius_nominal.push_back(nominal_map.reflector_radius);
        st.radius_free.push_back(options.radius_mode == RadiusMode::kHeld ? 0 : 1);
      }
    }
    internal::Reassociate(data, options, options.association_chi2, &st);
  }

  // Outliers: dropped and reported (refinement-notes.md section 5), then the final solve.
  auto final_solve = [&](const std::string& label) -> Status {
    BuildSpec spec;
    spec.loss_scale = options.loss_scales.back();
    spec.mount_held = held;
    BuiltProblem built = internal::BuildProblem(data, options, spec, &st);
    if (built.observations == 0) return Status::InvalidInput("no associated observations are left to refine");
    RoundSummary summary;
    summary.loss_scale = spec.loss_scale;
    summary.observations = built.observations;
    Status s = Solve(built.problem.get(), options, options.max_iterations, label, progress, &summary);
    result.rounds.push_back(summary);
    return s;
  };
  std::vector<std::pair<int, double>> gated;
  for (size_t i = 0; i < data.observations.size(); ++i) {
    st.dropped[i] = 0;
    if (st.assoc[i] < 0) continue;
    if (options.residual != ResidualType::kRawBeams) {
      const double e = internal::WhitenedResidual(data, st, static_cast<int>(i), st.assoc[i]).norm();
      st.dropped[i] = e > options.outlier_threshold ? 1 : 0;
      continue;
    }
    // Raw beams: judged by the beams (not the centre, whose error is made of
    // them: a cut on it would bias the map); a detection whose beams miss as a
    // whole is a wrong association, and the mixed pixels the gates let
    // through are dropped beam by beam.
    const double chi2 = internal::BeamChi2(data, options, st, static_cast<int>(i), st.assoc[i], &gated);
    if (chi2 > options.outlier_threshold * options.outlier_threshold) {
      st.dropped[i] = 1;
      continue;
    }
    for (const auto& g : gated) {
      if (std::abs(g.second) > options.outlier_threshold * st.beam_range_sigma) st.beam_dropped[g.first] = 1;
    }
  }
  Status s = final_solve("final (outliers dropped)");
  if (!s.ok()) return s;

  // Observability of the mount from its marginal information.
  internal::Marginals marginals;
  for (int attempt = 0; attempt < 2; ++attempt) {
    BuildSpec spec;
    spec.loss_scale = options.loss_scales.back();
    spec.mount_held = held;
    BuiltProblem built = internal::BuildProblem(data, options, spec, &st);
    marginals = internal::ComputeMarginals(&built, held, &st);
    if (!marginals.ok) {
      result.warnings.push_back("the covariance could not be computed; sigmas are not reported");
      break;
    }
    bool newly_held = false;
    const double limit[3] = {options.max_mount_sigma_xy, options.max_mount_sigma_xy, options.max_mount_sigma_yaw};
    for (int c = 0; c < 3; ++c) {
      if (held[c]) continue;
      const double sigma = std::sqrt(std::max(marginals.mount(c, c), 0.0));
      if (sigma <= limit[c]) continue;
      // Name the weakest direction of the information for the report.
      int weakest = -1;
      for (int e = 0; e < 3; ++e) {
        if (held[e]) continue;
        if (weakest < 0 || marginals.mount_eigenvalues(e) < marginals.mount_eigenvalues(weakest)) weakest = e;
      }
      std::string direction;
      for (int e = 0; e < 3 && weakest >= 0; ++e) {
        if (held[e]) continue;
        std::snprintf(buf, sizeof(buf), "%s%+.2f %s", direction.empty() ? "" : ", ",
                      marginals.mount_eigenvectors(e, weakest), kComponentName[e]);
        direction += buf;
      }
      std::snprintf(buf, sizeof(buf),
                    "marginal sigma %.3g %s exceeds %.3g (least-determined direction: %s); add turns%s or hold it",
                    c == 2 ? sigma : sigma, c == 2 ? "rad" : "m", limit[c], direction.c_str(),
                    data.has_odometry ? "" : " and wheel odometry");
      hold(c, MountComponentState::kHeldUnobservable, buf);
      newly_held = true;
    }
    if (!newly_held) break;
    // Held components go back to the drawing and the rest is solved again.
    for (int c = 0; c < 3; ++c) {
      if (held[c]) st.mount[c] = (c == 0 ? nominal_mount.T_vehicle_lidar.x
                                  : c == 1 ? nominal_mount.T_vehicle_lidar.y
                                           : nominal_mount.T_vehicle_lidar.theta);
    }
    s = final_solve("final (unobservable mount components held)");
    if (!s.ok()) return s;
  }
  result.reduced_chi2 = marginals.reduced_chi2;

  // Reflectors.
  std::vector<int> inliers(st.reflectors.size(), 0), outliers(st.reflectors.size(), 0);
  for (size_t i = 0; i < data.observations.size(); ++i) {
    if (st.assoc[i] < 0) continue;
    (st.dropped[i] ? outliers : inliers)[st.assoc[i]]++;
  }
  std::vector<int> cov_index(st.reflectors.size(), -1);
  {
    BuildSpec spec;
    spec.mount_held = held;
    BuiltProblem built = internal::BuildProblem(data, options, spec, &st);
    for (size_t i = 0; i < built.reflectors.size() && i < marginals.reflectors.size(); ++i) {
      cov_index[built.reflectors[i]] = static_cast<int>(i);
    }
  }
  result.map = nominal_map;
  result.map.reflectors.clear();
  if (options.residual == ResidualType::kRawBeams && options.radius_mode == RadiusMode::kPerMap) {
    result.map.reflector_radius = st.radii[0];
  }
  int weak = 0, unseen = 0;
  for (size_t j = 0; j < st.reflectors.size(); ++j) {
    ReflectorEstimate e;
    e.id = st.ids[j];
    e.nominal = st.nominal[j];
    e.refined = Eigen::Vector2d(st.reflectors[j][0], st.reflectors[j][1]);
    e.observations = inliers[j];
    e.outliers = outliers[j];
    if (marginals.ok && cov_index[j] >= 0) {
      e.has_covariance = true;
      e.covariance = marginals.reflectors[cov_index[j]];
      e.relative_covariance = marginals.reflectors_relative[cov_index[j]];
    }
    if (st.fixed[j]) {
      e.state = ReflectorState::kFixed;
      e.refined = e.nominal;
    } else if (inliers[j] == 0) {
      e.state = ReflectorState::kNotSeen;
      e.refined = e.nominal;
      ++unseen;
    } else {
      const double sigma_max =
          e.has_covariance ? std::sqrt(std::max(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(e.relative_covariance)
                                                    .eigenvalues()
                                                    .maxCoeff(),
                                                0.0))
                           : 0.0;
      if (inliers[j] < options.min_observations || sigma_max > options.max_reflector_sigma) {
        e.state = ReflectorState::kWeak;
        if (static_cast<int>(j) < num_mapped) e.refined = e.nominal;
        ++weak;
      } else {
        e.state = ReflectorState::kRefined;
      }
    }
    Reflector r;
    if (static_cast<int>(j) < num_mapped) {
      r = nominal_map.reflectors[j];
    } else {
      r.id = e.id;
      r.radius = nominal_map.reflector_radius;
    }
    r.position = e.refined;
    if (options.residual == ResidualType::kRawBeams && static_cast<int>(j) < num_mapped) {
      const int b = st.radius_of[j];
      const bool estimated = st.radius_free[b] && (options.radius_mode == RadiusMode::kPerMap ||
                                                   e.state == ReflectorState::kRefined);
      if (estimated) r.radius = st.radii[b];
      e.radius_estimated = estimated;
    }
    e.radius = r.radius;
    result.map.reflectors.push_back(r);
    if (static_cast<int>(j) < num_mapped) result.reflectors.push_back(e);
  }
  if (unseen > 0) {
    result.warnings.push_back(std::to_string(unseen) + " mapped reflector(s) were never seen in the logs; kept at their nominal positions");
  }
  if (weak > 0) {
    result.warnings.push_back(std::to_string(weak) + " reflector(s) were seen fewer than " +
                              std::to_string(options.min_observations) +
                              " times or are poorly determined; kept at their nominal positions");
  }
  if (!result.new_reflectors.empty()) {
    result.warnings.push_back(std::to_string(result.new_reflectors.size()) + kUnmappedReflectorsWarning +
                              (options.new_reflectors == NewReflectorPolicy::kAdd ? " (added to the map)"
                                                                                  : " (not added; use --add_new)"));
  }

  // Mount.
  result.mount.T_vehicle_lidar = Pose2(st.mount[0], st.mount[1], st.mount[2]);
  result.mount.has_sigma = true;
  for (int c = 0; c < 3; ++c) {
    if (held[c]) {
      result.mount.sigma(c) = c == 2 ? options.drawing_sigma_yaw : options.drawing_sigma_xy;
      result.warnings.push_back(std::string("mount ") + kComponentName[c] + " held at its prior: " + result.mount_reason[c]);
    } else {
      result.mount.sigma(c) = std::sqrt(std::max(marginals.mount(c, c), 0.0));
    }
  }
  if (held[0] && held[1]) {
    result.warnings.push_back("the mount position (x, y) is not observable from these logs");
  }
  {
    // Both states at the final beam noise, with every gated beam.
    const double clip = options.outlier_threshold * st.beam_range_sigma;
    State all = st;
    std::fill(all.beam_dropped.begin(), all.beam_dropped.end(), 0);
    result.residuals_before = MetricResiduals(data, options, base, true, clip);
    result.residuals_after = MetricResiduals(data, options, all, true, clip);
  }
  result.rms_before = Rms(result.residuals_before);
  result.rms_after = Rms(result.residuals_after);
  result.range_sigma = st.range_sigma;
  result.beam_range_sigma = st.beam_range_sigma;
  result.bearing_sigma = st.bearing_sigma;
  for (const auto& p : st.poses) result.keyframe_poses.emplace_back(p[0], p[1], p[2]);
  return result;
}

}  // namespace reflo::refine
