// The survey pipeline (survey.h).
#include "reflo/survey/survey.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>

#include "reflo/core/pose_solver.h"
#include "reflo/survey/constellation.h"

namespace reflo::survey {

namespace {

void Say(const ProgressFn& p, const std::string& line) {
  if (p) p(line);
}


// The rigid match of surveyed points to the drawing; an error when it does not lock.
Status MatchDrawing(const std::vector<Eigen::Vector2d>& points, const ReflectorMap& drawing,
                    const SurveyOptions& o, ConstellationMatch* match) {
  *match = MatchConstellation(points, drawing, ConstellationOptions(o.drawing_pair_tolerance, o.drawing_tolerance, 3),
                              o.drawing_tolerance);
  if (match->outcome != InitOutcome::kLocked) {
    return Status::InvalidInput(std::string("--drawing: the surveyed reflectors do not match the drawing (") +
                                ToString(match->outcome) + ")");
  }
  return Status::Ok();
}

// Anchors in the landmarks' frame: by constellation, or (with --initial_pose,
// whose frame is already the anchors') by proximity. Returns T_out_front and
// the anchored landmark id per anchor (0: not found).
StatusOr<Pose2> LocateAnchors(const SurveyInputs& in, const ReflectorMap& front, std::vector<int>* landmark_of) {
  const ReflectorMap& anchors = *in.anchors;
  const SurveyOptions& o = in.survey;
  landmark_of->assign(anchors.reflectors.size(), 0);
  std::vector<Eigen::Vector2d> points;
  for (const Reflector& r : anchors.reflectors) points.push_back(r.position);
  Pose2 T_front_anchor;
  ConstellationMatch m;
  // Each anchor, placed in the landmarks' frame by T_front_anchor, takes the nearest unused landmark within gate.
  auto by_proximity = [&](const Pose2& T, double gate) {
    m.map_index.assign(points.size(), -1);
    std::vector<char> used(front.reflectors.size(), 0);
    for (size_t a = 0; a < points.size(); ++a) {
      int best = -1;
      double best_d = gate;
      for (size_t j = 0; j < front.reflectors.size(); ++j) {
        const double d = (front.reflectors[j].position - T * points[a]).norm();
        if (!used[j] && d < best_d) {
          best_d = d;
          best = static_cast<int>(j);
        }
      }
      if (best >= 0) used[best] = 1;
      m.map_index[a] = best;
    }
  };
  if (in.initial_pose) {
    by_proximity(Pose2(), 2.0 * o.anchor_gate);
    T_front_anchor = Pose2();
  } else if (anchors.reflectors.size() < 3 && in.drawing) {
    // Two anchors fit a drive both ways round; the drawing's rigid fit to the
    // landmarks says which way (the anchors are surveyed in the drawing's
    // frame, which is off by at most its tolerance).
    std::vector<Eigen::Vector2d> landmarks;
    for (const Reflector& r : front.reflectors) landmarks.push_back(r.position);
    ConstellationMatch d;
    const Status drawn = MatchDrawing(landmarks, *in.drawing, o, &d);
    if (!drawn.ok()) return drawn;
    const Pose2 T_front_drawing = d.T_map_points.inverse();
    by_proximity(T_front_drawing, o.anchor_gate + o.drawing_tolerance);
    std::vector<PointPair> pairs;
    for (size_t a = 0; a < points.size(); ++a) {
      if (m.map_index[a] >= 0) pairs.push_back({points[a], front.reflectors[m.map_index[a]].position, 1.0});
    }
    T_front_anchor = T_front_drawing;
    if (pairs.size() == 2 &&
        SolveRigid2D(pairs.data(), static_cast<int>(pairs.size()), &T_front_anchor, nullptr) != SolveStatus::kOk) {
      return Status::InvalidInput("--anchors: the two anchors coincide");
    }
  } else {
    if (anchors.reflectors.size() < 3) {
      return Status::InvalidInput(
          "--anchors: 2 anchors match a drive both ways round (turned by 180 deg); give 3 or more, or --drawing "
          "or --initial_pose");
    }
    m = MatchConstellation(points, front, ConstellationOptions(o.anchor_pair_tolerance, o.anchor_gate, 3), o.anchor_gate);
    if (m.outcome == InitOutcome::kAmbiguous) {
      return Status::InvalidInput("--anchors: the anchors' constellation matches the surveyed reflectors in more than "
                                  "one place (a regular layout; scores " + std::to_string(m.score) + " and " +
                                  std::to_string(m.second_score) + "); choose anchors that do not repeat");
    }
    if (m.outcome != InitOutcome::kLocked) {
      return Status::InvalidInput("--anchors: the anchors were never seen in the drive (their constellation matches "
                                  "no surveyed reflectors; " + std::string(ToString(m.outcome)) + ")");
    }
    if (!(m.rms <= o.anchor_max_rms)) {
      return Status::InvalidInput("--anchors: the anchors fit the surveyed reflectors only to " +
                                  std::to_string(1e3 * m.rms).substr(0, 5) + " mm RMS (survey.anchor_max_rms " +
                                  std::to_string(1e3 * o.anchor_max_rms).substr(0, 5) +
                                  " mm): most likely some of them were never seen and a rival placement matched; "
                                  "drive past them, or give --drawing or --initial_pose");
    }
    T_front_anchor = m.T_map_points;
  }
  int found = 0;
  for (size_t a = 0; a < points.size(); ++a) {
    if (m.map_index[a] < 0) continue;
    (*landmark_of)[a] = front.reflectors[m.map_index[a]].id;
    ++found;
  }
  if (found < 2) {
    return Status::InvalidInput("--anchors: only " + std::to_string(found) + " of " +
                                std::to_string(points.size()) + " anchors were seen in the drive; at least 2 are needed");
  }
  return T_front_anchor.inverse();
}

ReflectorMap Transformed(const ReflectorMap& map, const Pose2& T) {
  ReflectorMap out = map;
  for (Reflector& r : out.reflectors) r.position = T * r.position;
  return out;
}

}  // namespace

std::vector<int> MergeCoincident(double merge_distance, std::vector<SurveyedReflector>* reflectors) {
  std::vector<int> merged;
  std::vector<SurveyedReflector>& r = *reflectors;
  for (size_t i = 0; i < r.size(); ++i) {
    for (size_t j = i + 1; j < r.size();) {
      if ((r[i].position - r[j].position).norm() >= merge_distance) {
        ++j;
        continue;
      }
      // Two estimates of one reflector from disjoint observations: combined
      // by their information where both have it, else by their counts.
      SurveyedReflector& a = r[i];
      const SurveyedReflector& b = r[j];
      if (a.anchor || b.anchor) {
        // An anchor is held at its surveyed coordinates.
        if (!a.anchor) {
          a.position = b.position;
          a.covariance = b.covariance;
          a.has_sigma = b.has_sigma;
        }
      } else if (a.has_sigma && b.has_sigma && a.covariance.determinant() > 0.0 &&
                 b.covariance.determinant() > 0.0) {
        const Eigen::Matrix2d ia = a.covariance.inverse(), ib = b.covariance.inverse();
        a.covariance = (ia + ib).inverse();
        a.position = a.covariance * (ia * a.position + ib * b.position);
      } else {
        const double wa = std::max(1, a.observations), wb = std::max(1, b.observations);
        a.position = (wa * a.position + wb * b.position) / (wa + wb);
        a.has_sigma = false;
      }
      a.observations += b.observations;
      a.sightings += b.sightings;
      a.anchor = a.anchor || b.anchor;
      merged.push_back(b.landmark);
      r.erase(r.begin() + j);
    }
  }
  return merged;
}

std::vector<std::string> SurveyWarnings(const refine::RefineResult& refined) {
  // Refine's advice, --add_new, is no option of survey's: here the unmapped ones are bright
  // things the front end did not make landmarks of.
  std::vector<std::string> warnings;
  for (const std::string& w : refined.warnings) {
    if (w.find(refine::kUnmappedReflectorsWarning) == std::string::npos) warnings.push_back(w);
  }
  if (!refined.new_reflectors.empty()) {
    warnings.push_back(std::to_string(refined.new_reflectors.size()) +
                       " bright object(s) in the logs are not in the map: seen too seldom, or too spread, for the "
                       "front end to make landmarks of them (transient reflections, a vest, a moving vehicle); "
                       "`reflo detect` shows where");
  }
  return warnings;
}

StatusOr<SurveyResult> RunSurvey(const SurveyInputs& in, const ProgressFn& progress) {
  if (in.scans == nullptr || in.scans->num_logs() == 0) return Status::InvalidInput("survey: no scan logs");
  Status valid = in.survey.Validate();
  if (!valid.ok()) return valid;
  SurveyResult out;
  const double radius = in.localizer.extraction.reflector_radius;

  // 1. Front end.
  auto front = SlamFrontEnd::Create(in.localizer, in.survey.slam, in.mount, in.initial_pose.value_or(Pose2()));
  if (!front.ok()) return front.status();
  for (int l = 0; l < in.scans->num_logs(); ++l) {
    (*front)->BeginLog(l < static_cast<int>(in.odometry.size()) ? in.odometry[l] : std::vector<OdomSample>{});
    long n = 0;
    Status s = in.scans->Read(l, [&](const Scan& scan) {
      (*front)->ProcessScan(scan);
      if (++n % 2000 == 0) {
        int live = 0;
        for (const Landmark& lm : (*front)->landmarks()) live += lm.removed ? 0 : 1;
        Say(progress, "front end: " + std::to_string(n) + " scans of " + in.scans->label(l) + ", " +
                          std::to_string(live) + " landmarks, " + std::to_string((*front)->closures().size()) +
                          " loop closures");
      }
    });
    if (!s.ok()) return s;
  }
  (*front)->Finish();
  out.landmarks = (*front)->landmarks();
  out.rejected = (*front)->rejected();
  out.closures = (*front)->closures();
  out.track = (*front)->track();
  ReflectorMap m0 = LandmarkMap(out.landmarks, radius);
  Say(progress, "front end: " + std::to_string(out.track.size()) + " scans tracked, " +
                    std::to_string(m0.reflectors.size()) + " landmarks, " + std::to_string(out.rejected.size()) +
                    " rejected candidates, " + std::to_string(out.closures.size()) + " loop closures");
  if (static_cast<int>(m0.reflectors.size()) < in.survey.min_landmarks) {
    return Status::InvalidInput("survey: the drive cannot determine a map: only " +
                                std::to_string(m0.reflectors.size()) + " reflector(s) were seen in " +
                                std::to_string(in.survey.slam.min_sightings) + "+ scans from places " +
                                std::to_string(in.survey.slam.min_baseline) + " m apart (at least " +
                                std::to_string(in.survey.min_landmarks) + " needed)");
  }

  // 2. Gauge.
  Pose2 T_out_front;
  std::vector<int> fixed;
  std::map<int, Eigen::Vector2d> anchored;  // landmark id -> surveyed position
  if (in.anchors) {
    std::vector<int> landmark_of;
    auto T = LocateAnchors(in, m0, &landmark_of);
    if (!T.ok()) return T.status();
    T_out_front = *T;
    for (size_t a = 0; a < landmark_of.size(); ++a) {
      if (landmark_of[a] == 0) continue;
      anchored[landmark_of[a]] = in.anchors->reflectors[a].position;
      fixed.push_back(landmark_of[a]);
    }
    out.frame_note = "map frame: the anchors' (" + std::to_string(fixed.size()) + " of " +
                     std::to_string(in.anchors->reflectors.size()) + " anchors recognized and held at their surveyed "
                     "coordinates)";
  } else if (in.initial_pose) {
    out.frame_note = "map frame: given by --initial_pose (the first scan's vehicle pose)";
  } else if (in.drawing) {
    out.frame_note = "map frame: the drawing's (best rigid fit of the surveyed reflectors to it)";
  } else {
    out.frame_note = "map frame: the vehicle's first pose (no --anchors or --initial_pose were given)";
  }
  m0 = Transformed(m0, T_out_front);
  for (Reflector& r : m0.reflectors) {
    const auto it = anchored.find(r.id);
    if (it != anchored.end()) r.position = it->second;
  }
  if (in.drawing && !in.anchors && !in.initial_pose) {
    std::vector<Eigen::Vector2d> points;
    for (const Reflector& r : m0.reflectors) points.push_back(r.position);
    ConstellationMatch m;
    const Status matched = MatchDrawing(points, *in.drawing, in.survey, &m);
    if (!matched.ok()) return matched;
    T_out_front = m.T_map_points * T_out_front;
    m0 = Transformed(m0, m.T_map_points);
  }
  for (TrackedScan& t : out.track) t.T_map_vehicle = T_out_front * t.T_map_vehicle;
  for (Landmark& l : out.landmarks) l.position = T_out_front * l.position;
  for (RejectedObject& r : out.rejected) {
    r.position = T_out_front * r.position;
    r.first = T_out_front * r.first;
    r.last = T_out_front * r.last;
  }

  // 3. Back end: the refinement's front end and batch problem over the landmarks.
  auto rfe = refine::FrontEnd::Create(in.localizer, m0, nullptr, in.mount, in.keyframes);
  if (!rfe.ok()) return rfe.status();
  for (int l = 0; l < in.scans->num_logs(); ++l) {
    Status s = (*rfe)->BeginLog(l < static_cast<int>(in.odometry.size()) ? in.odometry[l] : std::vector<OdomSample>{});
    if (!s.ok()) return s;
    long n = 0;
    s = in.scans->Read(l, [&](const Scan& scan) {
      (*rfe)->Process(scan);
      if (++n % 2000 == 0) Say(progress, "back end: " + std::to_string(n) + " scans of " + in.scans->label(l));
    });
    if (!s.ok()) return s;
    s = (*rfe)->EndLog();
    if (!s.ok()) return s;
  }
  out.data = (*rfe)->TakeData();
  Say(progress, "back end: " + std::to_string(out.data.scans_localized) + " of " +
                    std::to_string(out.data.scans_processed) + " scans localized on the landmarks, " +
                    std::to_string(out.data.keyframes.size()) + " keyframes, " +
                    std::to_string(out.data.observations.size()) + " detections");
  if (out.data.keyframes.empty()) {
    return Status::InvalidInput("survey: no scan could be localized on the surveyed landmarks; no map determined");
  }
  refine::RefineOptions ro = in.refine;
  // Every landmark free: with anchors the gauge is theirs and the drawing prior
  // becomes a formality; without, the weak prior at the front end's estimate
  // (weight ~1e-5 of the data's) only holds the frame.
  if (!fixed.empty()) ro.map_sigma = std::max(ro.map_sigma, 1.0);
  auto refined = refine::Refine(out.data, m0, in.mount, fixed, ro,
                                [&](const std::string& line) { Say(progress, "solver: " + line); });
  if (!refined.ok()) return refined.status();
  out.refined = std::move(*refined);
  out.sigma_relative = fixed.empty();

  // 4. Result reflectors, identity.
  std::map<int, const Landmark*> landmark_by_id;
  for (const Landmark& l : out.landmarks) landmark_by_id[l.id] = &l;
  for (size_t j = 0; j < out.refined.reflectors.size(); ++j) {
    const refine::ReflectorEstimate& e = out.refined.reflectors[j];
    // A landmark the batch could not place (too few keyframe observations, or
    // never associated) would go out at its front-end estimate, which nothing
    // checked: left out, and said so.
    if (e.state == refine::ReflectorState::kWeak || e.state == refine::ReflectorState::kNotSeen) {
      out.undetermined.push_back(e.id);
      continue;
    }
    SurveyedReflector r;
    r.landmark = e.id;
    r.position = out.refined.map.reflectors[j].position;
    r.has_sigma = e.has_covariance;
    r.covariance = out.sigma_relative ? e.relative_covariance : e.covariance;
    r.observations = e.observations;
    r.state = e.state;
    r.anchor = anchored.count(e.id) > 0;
    const auto it = landmark_by_id.find(e.id);
    if (it != landmark_by_id.end()) r.sightings = it->second->sightings;
    out.reflectors.push_back(r);
  }
  out.merged = MergeCoincident(in.survey.slam.merge_distance, &out.reflectors);
  // Order of first sighting.
  std::stable_sort(out.reflectors.begin(), out.reflectors.end(), [&](const SurveyedReflector& a, const SurveyedReflector& b) {
    return landmark_by_id[a.landmark]->first_seen < landmark_by_id[b.landmark]->first_seen;
  });
  int next_id = 1;
  if (in.drawing) {
    std::vector<Eigen::Vector2d> points;
    for (const SurveyedReflector& r : out.reflectors) points.push_back(r.position);
    ConstellationMatch m;
    const Status matched = MatchDrawing(points, *in.drawing, in.survey, &m);
    if (!matched.ok()) return matched;
    out.T_drawing_survey = m.T_map_points;
    std::vector<char> found(in.drawing->reflectors.size(), 0);
    for (const Reflector& d : in.drawing->reflectors) next_id = std::max(next_id, d.id + 1);
    for (size_t i = 0; i < out.reflectors.size(); ++i) {
      const int k = m.map_index[i];
      if (k < 0) continue;
      out.reflectors[i].id = in.drawing->reflectors[k].id;
      out.reflectors[i].on_drawing = true;
      out.reflectors[i].drawing_offset = (m.T_map_points * points[i] - in.drawing->reflectors[k].position).norm();
      found[k] = 1;
    }
    for (size_t k = 0; k < found.size(); ++k) {
      if (!found[k]) out.drawing_not_found.push_back(in.drawing->reflectors[k].id);
    }
  }
  for (SurveyedReflector& r : out.reflectors) {
    if (r.on_drawing) continue;
    r.id = next_id++;
    if (in.drawing) out.not_on_drawing.push_back(r.id);
  }
  out.map = out.refined.map;
  out.map.frame = "map";
  out.map.reflectors.clear();
  for (const SurveyedReflector& r : out.reflectors) {
    Reflector m;
    m.id = r.id;
    m.position = r.position;
    m.radius = radius;
    out.map.reflectors.push_back(m);
  }
  if (static_cast<int>(out.map.reflectors.size()) < in.survey.min_landmarks) {
    return Status::InvalidInput("survey: too few reflectors determined for a map");
  }

  // Odometry scale per log: refined keyframe path length over the odometry's.
  out.odometry_scale.assign(out.data.num_logs, std::numeric_limits<double>::quiet_NaN());
  std::vector<double> driven(out.data.num_logs, 0.0), odo(out.data.num_logs, 0.0);
  for (size_t k = 1; k < out.data.keyframes.size() && k < out.refined.keyframe_poses.size(); ++k) {
    const refine::Keyframe& kf = out.data.keyframes[k];
    if (!kf.has_odometry || out.data.keyframes[k - 1].log != kf.log) continue;
    driven[kf.log] += (out.refined.keyframe_poses[k].translation() - out.refined.keyframe_poses[k - 1].translation()).norm();
    odo[kf.log] += kf.odometry_distance;
  }
  for (int l = 0; l < out.data.num_logs; ++l) {
    if (odo[l] > 1.0) out.odometry_scale[l] = driven[l] / odo[l];
  }
  out.warnings = SurveyWarnings(out.refined);
  if (!out.merged.empty()) {
    out.warnings.push_back(std::to_string(out.merged.size()) +
                           " landmark pair(s) placed by the batch solve closer than survey.slam.merge_distance were "
                           "merged: one reflector the front end had made twice (its drift between two visits)");
  }
  if (!out.undetermined.empty()) {
    out.warnings.push_back(std::to_string(out.undetermined.size()) +
                           " landmark(s) of the front end were left out of the map: the batch solve could not "
                           "determine them (fewer than " + std::to_string(ro.min_observations) +
                           " keyframe observations, or never associated)");
  }
  return out;
}

}  // namespace reflo::survey
