// The survey's incremental reflector SLAM (slam_front_end.h).
#include "reflo/survey/slam_front_end.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "reflo/core/map_index.h"
#include "reflo/core/matcher.h"
#include "reflo/core/motion_model.h"
#include "reflo/core/pose_solver.h"
#include "reflo/core/reflector_extractor.h"
#include "reflo/core/scan_twist.h"
#include "reflo/survey/constellation.h"

namespace reflo::survey {

const char* ToString(RejectReason r) {
  switch (r) {
    case RejectReason::kMoving: return "moving";
    case RejectReason::kInconsistent: return "inconsistent sightings";
    case RejectReason::kFewSightings: return "too few sightings";
    case RejectReason::kOnePlace: return "seen from one place only";
    case RejectReason::kVanished: return "vanished (beams later passed through it)";
  }
  return "?";
}

ReflectorMap LandmarkMap(const std::vector<Landmark>& landmarks, double radius) {
  ReflectorMap map;
  map.reflector_radius = radius;
  for (const Landmark& l : landmarks) {
    if (l.removed) continue;
    Reflector r;
    r.id = l.id;
    r.position = l.position;
    r.radius = radius;
    map.reflectors.push_back(r);
  }
  return map;
}

namespace {

struct Candidate {
  std::vector<Eigen::Vector2d> points;  // map frame, per sighting
  double range_sum = 0.0;               // m, of the sightings (for the range-scaled limits)
  Eigen::Vector2d seen_min, seen_max;   // LiDAR positions of the sightings
  double first_seen = 0.0, last_seen = 0.0;
  int last_scan = -1;
  bool moving = false;  // already rejected: it only absorbs its further sightings

  Eigen::Vector2d Mean() const {
    Eigen::Vector2d s = Eigen::Vector2d::Zero();
    for (const auto& p : points) s += p;
    return s / static_cast<double>(points.size());
  }
  double Spread() const {
    const Eigen::Vector2d m = Mean();
    double s = 0.0;
    for (const auto& p : points) s += (p - m).squaredNorm();
    return std::sqrt(s / points.size());
  }
  double Baseline() const { return (seen_max - seen_min).norm(); }
  // Distance between the means of the first and the last third of the sightings.
  double Drift() const {
    const size_t k = std::max<size_t>(1, points.size() / 3);
    Eigen::Vector2d a = Eigen::Vector2d::Zero(), b = Eigen::Vector2d::Zero();
    for (size_t i = 0; i < k; ++i) {
      a += points[i];
      b += points[points.size() - 1 - i];
    }
    return (a - b).norm() / static_cast<double>(k);
  }
};

Pose2 Blend(const Pose2& delta, double f) {
  // A fraction f of a small map-frame correction (linear in x, y, theta).
  return Pose2(f * delta.x, f * delta.y, f * delta.theta);
}

}  // namespace

class SlamFrontEnd::Impl {
 public:
  Impl(const LocalizerOptions& localizer, const SlamOptions& options, const Mount& mount, const Pose2& start)
      : loc_(localizer), opt_(options), mount_(mount), start_(start), extractor_(localizer.extraction),
        motion_(localizer.motion) {
    detections_.reserve(localizer.extraction.max_detections);
  }

  void BeginLog(std::vector<OdomSample> odometry) {
    ++log_;
    odometry_ = std::move(odometry);
    odometry_fed_ = 0;
    motion_ = MotionModel(loc_.motion);
    has_pose_ = false;
  }

  void ProcessScan(const Scan& scan) {
    extractor_.Extract(scan, &detections_);
    ProcessDetections(scan.EndTime(), detections_, &scan);
  }

  void ProcessDetections(double t_end, const std::vector<Detection>& dets, const Scan* scan) {
    if (log_ < 0) BeginLog({});
    ++scan_index_;
    while (odometry_fed_ < odometry_.size() && odometry_[odometry_fed_].stamp <= t_end) {
      motion_.AddOdometry(odometry_[odometry_fed_++]);
    }
    CloseStaleCandidates(t_end);
    // De-skew to the scan end with the motion model's twist.
    Eigen::Vector3d twist = has_pose_ ? motion_.DeskewTwist(t_end) : Eigen::Vector3d::Zero();
    Deskew(dets, t_end, twist);
    Pose2 T_map_vehicle;
    PredictionNoise noise{0.0, 0.0};
    if (has_pose_) {
      T_map_vehicle = motion_.Predict(t_end);
      noise = motion_.Noise(t_end);
    } else if (log_ == 0 && !started_) {
      T_map_vehicle = start_;
      started_ = true;
    } else if (!Relocate(t_end, &T_map_vehicle)) {
      ++skipped_;
      return;
    }
    const Pose2 T_pred = T_map_vehicle * mount_.T_vehicle_lidar;
    Pose2 T_map_lidar = T_pred;
    std::vector<int> match_of(p_end_.size(), -1);  // landmark index per detection
    int matched = Track(noise, &T_map_lidar, &match_of);
    if (has_pose_ && LiveLandmarks() >= 3 && static_cast<int>(dets.size()) >= 3 &&
        matched < std::max(3, static_cast<int>(dets.size()) / 2)) {
      matched = SearchYawRate(dets, t_end, noise, &twist, &T_map_lidar, &match_of, matched);
    }
    if (matched >= 3) matched = ScanYawRate(dets, t_end, scan, noise, &twist, &T_map_lidar, &match_of, matched);
    T_map_vehicle = T_map_lidar * mount_.T_vehicle_lidar.inverse();
    has_pose_ = true;
    motion_.AddPose(t_end, T_map_vehicle);

    const Eigen::Vector2d lidar = T_map_lidar.translation();
    std::vector<char> seen(landmarks_.size(), 0);
    for (size_t i = 0; i < p_end_.size(); ++i) {
      const int j = match_of[i];
      if (j < 0) continue;
      Landmark& l = landmarks_[j];
      const Eigen::Vector2d p = T_map_lidar * p_end_[i];
      l.sum += p;
      ++l.sightings;
      l.position = l.sum / l.sightings;
      l.last_seen = t_end;
      l.passes_after_last = 0;
      l.seen_min = l.seen_min.cwiseMin(lidar);
      l.seen_max = l.seen_max.cwiseMax(lidar);
      seen[j] = 1;
    }
    if (scan != nullptr) CountPassThroughs(*scan, T_map_lidar, twist.z(), t_end, seen);

    // Unmatched detections feed the candidates.
    for (size_t i = 0; i < p_end_.size(); ++i) {
      if (match_of[i] >= 0) continue;
      AddToCandidate(T_map_lidar * p_end_[i], lidar, t_end);
    }
    // Promotion (with the closure check for suspects). While bootstrapping
    // every consistent candidate of this scan is promoted at once: tracking on
    // the first two or three alone would smear the others.
    const bool bootstrap = LiveLandmarks() < opt_.bootstrap_landmarks;
    for (size_t c = 0; c < candidates_.size(); ++c) {
      Candidate& cand = candidates_[c];
      if (cand.last_scan != scan_index_) continue;
      if (static_cast<int>(cand.points.size()) < opt_.min_sightings) continue;
      const double grow = 1.0 + opt_.limit_growth_per_m * cand.range_sum / cand.points.size();
      if (cand.Drift() > opt_.max_candidate_drift * grow || cand.Spread() > opt_.max_candidate_spread * grow) {
        // Moving, or not one solid object: reported, and its next sightings start afresh.
        cand.moving = true;
        Close(cand);
        cand.points.clear();
        continue;
      }
      if (!bootstrap && cand.Baseline() < opt_.min_baseline) continue;
      const Eigen::Vector2d mean = cand.Mean();
      if (!bootstrap && Suspect(mean, seen)) {
        int tracked = 0;
        for (size_t i = 0; i < p_end_.size(); ++i) tracked += match_of[i] >= 0;
        if (TryClosure(t_end, tracked, &T_map_lidar)) {
          // The pose moved: the rest of this scan's candidates wait for the next scan.
          T_map_vehicle = T_map_lidar * mount_.T_vehicle_lidar.inverse();
          motion_.Reset(true);
          motion_.AddPose(t_end, T_map_vehicle);
          break;
        }
      }
      if (NearLandmark(mean, opt_.merge_distance) >= 0) {
        // Never a duplicate: it joins the landmark it lies on.
        Landmark& l = landmarks_[NearLandmark(mean, opt_.merge_distance)];
        for (const auto& p : cand.points) l.sum += p;
        l.sightings += static_cast<int>(cand.points.size());
        l.position = l.sum / l.sightings;
        cand.points.clear();
        continue;
      }
      Promote(cand, t_end);
      cand.points.clear();
    }
    candidates_.erase(std::remove_if(candidates_.begin(), candidates_.end(),
                                     [](const Candidate& c) { return c.points.empty(); }),
                      candidates_.end());

    TrackedScan ts;
    ts.log = log_;
    ts.stamp = t_end;
    ts.T_map_vehicle = T_map_vehicle;
    ts.detected = static_cast<int>(dets.size());
    ts.matched = matched;
    ts.measured = matched >= 2;
    track_.push_back(ts);
  }

  void Finish() {
    for (Candidate& c : candidates_) Close(c);
    candidates_.clear();
    for (Landmark& l : landmarks_) {
      if (l.removed || l.passes_after_last < opt_.vanish_scans) continue;
      l.removed = true;
      RejectedObject r;
      r.reason = RejectReason::kVanished;
      r.position = l.position;
      r.first = r.last = l.position;
      r.sightings = l.sightings;
      r.baseline = (l.seen_max - l.seen_min).norm();
      r.first_seen = l.first_seen;
      r.last_seen = l.last_seen;
      r.landmark_id = l.id;
      rejected_.push_back(r);
    }
    MergeNear();
  }

  std::vector<Landmark> landmarks_;
  std::vector<RejectedObject> rejected_;
  std::vector<ClosureEvent> closures_;
  std::vector<TrackedScan> track_;
  int skipped_ = 0;

 private:
  int LiveLandmarks() const {
    int n = 0;
    for (const Landmark& l : landmarks_) n += l.removed ? 0 : 1;
    return n;
  }

  // Rebuilds the index of live landmarks when they changed.
  void RefreshIndex() {
    if (!index_dirty_) return;
    live_map_ = LandmarkMap(landmarks_, loc_.extraction.reflector_radius);
    live_index_.clear();
    for (size_t j = 0; j < landmarks_.size(); ++j) {
      if (!landmarks_[j].removed) live_index_.push_back(static_cast<int>(j));
    }
    index_ = std::make_unique<MapIndex>(live_map_, loc_.matching.grid_cell);
    matcher_ = std::make_unique<NavigationMatcher>(loc_.matching, index_.get(), loc_.extraction.max_detections);
    index_dirty_ = false;
  }

  void Deskew(const std::vector<Detection>& dets, double t_end, const Eigen::Vector3d& twist) {
    p_end_.clear();
    for (const Detection& d : dets) {
      p_end_.push_back(loc_.motion.deskew == DeskewMode::kOff
                           ? d.p_lidar
                           : DeskewToEnd(d.p_lidar, d.time, t_end, twist, mount_.T_vehicle_lidar));
    }
  }

  // A corner entered without odometry: the history's yaw rate lags, the
  // de-skew bends the scan and the prediction points wrong, so too few
  // detections match. Tries yaw rates around the predicted one (prediction
  // and de-skew both) and keeps the one that matches most.
  int SearchYawRate(const std::vector<Detection>& dets, double t_end, const PredictionNoise& noise,
                    Eigen::Vector3d* twist, Pose2* T_map_lidar, std::vector<int>* match_of, int matched) {
    const double dt = t_end - motion_.last_stamp();
    if (!(dt > 0.0) || dt > 0.5) return matched;
    const Pose2 last = motion_.last_pose();
    int best = matched;
    Eigen::Vector3d best_twist = *twist;
    Pose2 best_T = *T_map_lidar;
    std::vector<int> best_match = *match_of;
    static constexpr double kSteps[] = {-0.8, -0.5, -0.3, -0.15, 0.15, 0.3, 0.5, 0.8};  // rad/s
    for (double step : kSteps) {
      Eigen::Vector3d w = *twist;
      w.z() += step;
      Deskew(dets, t_end, w);
      // From the last pose with the mean of the old and the tried rate.
      Eigen::Vector3d mean = w;
      mean.z() = 0.5 * (w.z() + motion_.Twist(motion_.last_stamp()).z());
      Pose2 T = (last * ExpSE2(mean, dt)) * mount_.T_vehicle_lidar;
      std::vector<int> m(p_end_.size(), -1);
      const int n = Track(noise, &T, &m);
      if (n > best) {
        best = n;
        best_twist = w;
        best_T = T;
        best_match = m;
      }
    }
    *twist = best_twist;
    Deskew(dets, t_end, best_twist);
    *T_map_lidar = best_T;
    *match_of = best_match;
    return best;
  }

  // The yaw rate the scan's own matches imply (core/scan_twist.h), as the
  // localizer does: de-skewing with a lagging history rate bends a scan taken
  // in a corner, and the bent scan then misplaces the heading.
  int ScanYawRate(const std::vector<Detection>& dets, double t_end, const Scan* scan, const PredictionNoise& noise,
                  Eigen::Vector3d* twist, Pose2* T_map_lidar, std::vector<int>* match_of, int matched) {
    std::vector<TimedMatch> tm;
    for (size_t i = 0; i < dets.size(); ++i) {
      const int j = (*match_of)[i];
      if (j < 0) continue;
      TimedMatch m;
      m.p_lidar = dets[i].p_lidar;
      m.time = dets[i].time;
      m.p_map = landmarks_[j].position;
      tm.push_back(m);
    }
    const double t_start = scan != nullptr ? scan->stamp : t_end;
    ScanTwistResult r;
    if (tm.size() < 3 || !EstimateScanYawRate(tm.data(), static_cast<int>(tm.size()), t_end, 0.5 * (t_start + t_end),
                                              0.0, *twist, *T_map_lidar, mount_.T_vehicle_lidar, &r)) {
      return matched;
    }
    if (std::abs(r.yaw_rate - twist->z()) < 0.02) return matched;  // the de-skew was right
    Eigen::Vector3d w = *twist;
    w.z() = r.yaw_rate;
    Deskew(dets, t_end, w);
    Pose2 T = r.T_map_lidar;
    std::vector<int> m(p_end_.size(), -1);
    const int n = Track(noise, &T, &m);
    if (n < matched) {
      Deskew(dets, t_end, *twist);
      return matched;
    }
    *twist = w;
    *T_map_lidar = T;
    *match_of = m;
    return n;
  }

  // Gated matching and the range/bearing solve; returns the matches kept.
  int Track(const PredictionNoise& noise, Pose2* T_map_lidar, std::vector<int>* match_of) {
    if (LiveLandmarks() == 0 || p_end_.empty()) return 0;
    RefreshIndex();
    std::vector<Match> matches;
    matcher_->AssociateWithSigma(p_end_, *T_map_lidar, noise.sigma_xy, noise.sigma_theta, &matches);
    std::vector<RangeBearing> obs;
    std::vector<int> det_of;
    for (const Match& m : matches) {
      if (m.detection < 0 || m.map_index < 0) continue;
      const Eigen::Vector2d& p = p_end_[m.detection];
      obs.push_back(RangeBearing{live_map_.reflectors[m.map_index].position, p.norm(), std::atan2(p.y(), p.x())});
      det_of.push_back(m.detection);
      (*match_of)[m.detection] = live_index_[m.map_index];
    }
    if (obs.size() < 2) {
      // Too little to solve: keep the prediction, but let a single match still count as a sighting.
      return static_cast<int>(obs.size());
    }
    for (int round = 0; round < 3; ++round) {
      Pose2 T = *T_map_lidar;
      if (RefinePoseRangeBearing(obs.data(), static_cast<int>(obs.size()), loc_.refinement, &T, nullptr, nullptr) !=
          SolveStatus::kOk) {
        break;
      }
      // Drop the worst match above the residual limit and solve again.
      int worst = -1;
      double worst_e = opt_.max_residual;
      for (size_t k = 0; k < obs.size(); ++k) {
        const Eigen::Vector2d q = T * Eigen::Vector2d(obs[k].range * std::cos(obs[k].bearing),
                                                       obs[k].range * std::sin(obs[k].bearing));
        const double e = (q - obs[k].p_map).norm();
        if (e > worst_e) {
          worst_e = e;
          worst = static_cast<int>(k);
        }
      }
      if (worst >= 0 && obs.size() <= 2) {
        // Two matches that disagree: neither can be trusted, the prediction stands.
        for (int d : det_of) (*match_of)[d] = -1;
        return 0;
      }
      if (worst < 0) {
        *T_map_lidar = T;
        break;
      }
      (*match_of)[det_of[worst]] = -1;
      obs.erase(obs.begin() + worst);
      det_of.erase(det_of.begin() + worst);
    }
    return static_cast<int>(obs.size());
  }

  // omega: the yaw rate during the scan; beam k looked along angle_min + k*inc
  // from a LiDAR turned by -omega * (t_end - t_k) against its pose at t_end.
  void CountPassThroughs(const Scan& scan, const Pose2& T_map_lidar, double omega, double t_end,
                         const std::vector<char>& seen) {
    const int n = scan.size();
    if (n < 5 || scan.angle_increment == 0.0) return;
    const double inc = scan.angle_increment;
    const double lag = omega * scan.time_increment;
    if (std::abs(inc + lag) < 1e-9) return;
    const Pose2 T_lidar_map = T_map_lidar.inverse();
    for (size_t j = 0; j < landmarks_.size(); ++j) {
      Landmark& l = landmarks_[j];
      if (l.removed || (j < seen.size() && seen[j])) continue;
      const Eigen::Vector2d q = T_lidar_map * l.position;
      const double range = q.norm();
      if (range > opt_.vanish_max_range || range < loc_.extraction.min_range + 0.2) continue;
      // angle_min + k*inc = bearing + omega*(t_end - stamp - k*dt), bearing taken modulo 2 pi.
      double a = std::atan2(q.y(), q.x()) + omega * (t_end - scan.stamp) - scan.angle_min;
      a -= 2.0 * kPi * std::floor(a / (2.0 * kPi));
      if (inc < 0.0) a -= 2.0 * kPi;
      const long k = std::lround(a / (inc + lag));
      bool through = true;
      for (long b = k - 2; b <= k + 2 && through; ++b) {
        if (b < 0 || b >= n) {
          through = false;
          break;
        }
        const double r = scan.ranges[b];
        if (Scan::IsReturn(r) && r < range + opt_.pass_margin) through = false;
      }
      if (!through) continue;
      ++l.passes_after_last;
      ++l.passes_total;
    }
  }

  void AddToCandidate(const Eigen::Vector2d& p, const Eigen::Vector2d& lidar, double t) {
    Candidate* best = nullptr;
    double best_d = opt_.candidate_gate;
    for (Candidate& c : candidates_) {
      if (c.last_scan == scan_index_) continue;  // one detection per candidate per scan
      const double d = (c.points.back() - p).norm();
      if (d < best_d) {
        best_d = d;
        best = &c;
      }
    }
    if (best == nullptr) {
      candidates_.emplace_back();
      best = &candidates_.back();
      best->seen_min = best->seen_max = lidar;
      best->first_seen = t;
    }
    best->points.push_back(p);
    best->range_sum += (p - lidar).norm();
    best->seen_min = best->seen_min.cwiseMin(lidar);
    best->seen_max = best->seen_max.cwiseMax(lidar);
    best->last_seen = t;
    best->last_scan = scan_index_;
  }

  void CloseStaleCandidates(double t) {
    for (Candidate& c : candidates_) {
      if (t - c.last_seen > opt_.candidate_timeout) {
        Close(c);
        c.points.clear();
      }
    }
    candidates_.erase(std::remove_if(candidates_.begin(), candidates_.end(),
                                     [](const Candidate& c) { return c.points.empty(); }),
                      candidates_.end());
  }

  void Close(const Candidate& c) {
    if (c.points.empty()) return;
    // Stray detections of a landmark (a partly hidden reflector's biased
    // centre, a missed gate) are not objects of their own.
    if (NearLandmark(c.Mean(), opt_.suspect_distance * 0.25) >= 0) return;
    RejectedObject r;
    r.position = c.Mean();
    r.first = c.points.front();
    r.last = c.points.back();
    r.sightings = static_cast<int>(c.points.size());
    r.spread = c.Spread();
    r.baseline = c.Baseline();
    r.first_seen = c.first_seen;
    r.last_seen = c.last_seen;
    if (c.moving) {
      // A walker covers decimetres while a candidate collects its sightings;
      // a biased or ghost detection wanders by centimetres.
      r.reason = c.Drift() > opt_.moving_distance ? RejectReason::kMoving : RejectReason::kInconsistent;
    } else if (r.sightings < opt_.min_sightings) {
      // Single glints are noise, not objects: not worth a report line each.
      if (r.sightings < 2) return;
      r.reason = RejectReason::kFewSightings;
    } else {
      r.reason = RejectReason::kOnePlace;
    }
    // A moving object leaves many candidates along its path: one report for it.
    if (r.reason == RejectReason::kMoving && !rejected_.empty()) {
      for (RejectedObject& o : rejected_) {
        if (o.reason == RejectReason::kMoving && c.first_seen - o.last_seen < opt_.candidate_timeout &&
            (o.last - r.first).norm() < 1.0) {
          o.last = r.last;
          o.last_seen = r.last_seen;
          o.sightings += r.sightings;
          o.spread = std::max(o.spread, r.spread);
          return;
        }
      }
    }
    rejected_.push_back(r);
  }

  void Promote(const Candidate& c, double t) {
    Landmark l;
    l.id = static_cast<int>(landmarks_.size()) + 1;
    for (const auto& p : c.points) l.sum += p;
    l.sightings = static_cast<int>(c.points.size());
    l.position = l.sum / l.sightings;
    l.first_seen = c.first_seen;
    l.last_seen = c.last_seen;
    l.created = t;
    l.seen_min = c.seen_min;
    l.seen_max = c.seen_max;
    landmarks_.push_back(l);
    index_dirty_ = true;
  }

  int NearLandmark(const Eigen::Vector2d& p, double radius) const {
    int best = -1;
    double best_d = radius;
    for (size_t j = 0; j < landmarks_.size(); ++j) {
      if (landmarks_[j].removed) continue;
      const double d = (landmarks_[j].position - p).norm();
      if (d < best_d) {
        best_d = d;
        best = static_cast<int>(j);
      }
    }
    return best;
  }

  // A candidate near a landmark this scan did not match: maybe that landmark, seen from a drifted pose.
  bool Suspect(const Eigen::Vector2d& p, const std::vector<char>& seen) const {
    for (size_t j = 0; j < landmarks_.size(); ++j) {
      // Landmarks promoted during this scan lie beyond seen: not matched in it.
      if (landmarks_[j].removed || (j < seen.size() && seen[j])) continue;
      if ((landmarks_[j].position - p).norm() < opt_.suspect_distance) return true;
    }
    return false;
  }

  // Constellation match of this scan's detections against every landmark
  // near the tracked pose; on an unambiguous lock that moves the pose, the
  // pose and the landmarks made since the track left the matched ones are corrected.
  // tracked: the detections the tracked pose matched in this scan. A closure
  // must explain more of them: in a regular layout the constellation also
  // locks on a few landmarks of a rack's other face (survey_warehouse seed 3:
  // 5 landmarks, a 1.29 m shift across the rack, while the track, 28 mm off,
  // matched 12; the true closures of seeds 1-3 explain 12 / 13 / 9 where the
  // drifted track matched 9 / 10 / 7).
  bool TryClosure(double t, int tracked, Pose2* T_map_lidar) {
    RefreshIndex();
    if (static_cast<int>(live_map_.reflectors.size()) < opt_.closure_min_inliers) return false;
    InitOptions io = loc_.init;
    io.min_reflectors = opt_.closure_min_inliers;
    SearchRegion region{T_map_lidar->translation(), opt_.closure_radius};
    const ConstellationMatch m =
        MatchConstellation(p_end_, live_map_, io, io.verify_gate, &region);
    if (m.outcome != InitOutcome::kLocked || m.inliers < opt_.closure_min_inliers || m.inliers <= tracked) {
      return false;
    }
    const Pose2 delta = m.T_map_points * T_map_lidar->inverse();  // map-frame correction
    const double shift = (m.T_map_points.translation() - T_map_lidar->translation()).norm();
    if (shift < opt_.closure_min_shift) return false;
    // When did the track last see the landmarks it now returns to?
    double t_branch = -std::numeric_limits<double>::infinity();
    for (int idx : m.map_index) {
      if (idx < 0) continue;
      const Landmark& l = landmarks_[live_index_[idx]];
      if (l.last_seen < t - 1.0) t_branch = std::max(t_branch, l.last_seen);
    }
    if (!std::isfinite(t_branch)) t_branch = t;  // nothing old: the whole correction is local
    for (Landmark& l : landmarks_) {
      if (l.removed || l.created <= t_branch) continue;
      const double f = t > t_branch ? std::clamp((l.created - t_branch) / (t - t_branch), 0.0, 1.0) : 1.0;
      const Pose2 d = Blend(delta, f);
      const Eigen::Vector2d moved = d * l.position;
      l.sum += (moved - l.position) * l.sightings;
      l.position = moved;
    }
    for (Candidate& c : candidates_) {
      for (auto& p : c.points) p = delta * p;
    }
    ClosureEvent e;
    e.stamp = t;
    e.inliers = m.inliers;
    e.shift = shift;
    e.rotation = NormalizeAngle(m.T_map_points.theta - T_map_lidar->theta);
    e.score = m.score;
    e.second_score = m.second_score;
    closures_.push_back(e);
    *T_map_lidar = m.T_map_points;
    index_dirty_ = true;
    MergeNear();
    return true;
  }

  // A later drive: global constellation match against all landmarks.
  bool Relocate(double t, Pose2* T_map_vehicle) {
    RefreshIndex();
    if (live_map_.reflectors.size() < 3) return false;
    const ConstellationMatch m = MatchConstellation(p_end_, live_map_, loc_.init, loc_.init.verify_gate, nullptr);
    if (m.outcome != InitOutcome::kLocked) return false;
    (void)t;
    *T_map_vehicle = m.T_map_points * mount_.T_vehicle_lidar.inverse();
    return true;
  }

  void MergeNear() {
    for (size_t a = 0; a < landmarks_.size(); ++a) {
      if (landmarks_[a].removed) continue;
      for (size_t b = a + 1; b < landmarks_.size(); ++b) {
        Landmark& lb = landmarks_[b];
        if (lb.removed || (lb.position - landmarks_[a].position).norm() >= opt_.merge_distance) continue;
        Landmark& la = landmarks_[a];
        la.sum += lb.sum;
        la.sightings += lb.sightings;
        la.position = la.sum / la.sightings;
        la.last_seen = std::max(la.last_seen, lb.last_seen);
        la.seen_min = la.seen_min.cwiseMin(lb.seen_min);
        la.seen_max = la.seen_max.cwiseMax(lb.seen_max);
        lb.removed = true;
        index_dirty_ = true;
      }
    }
  }

  LocalizerOptions loc_;
  SlamOptions opt_;
  Mount mount_;
  Pose2 start_;
  ReflectorExtractor extractor_;
  MotionModel motion_;
  std::vector<Detection> detections_;
  std::vector<Eigen::Vector2d> p_end_;
  std::vector<OdomSample> odometry_;
  size_t odometry_fed_ = 0;
  int log_ = -1;
  int scan_index_ = 0;
  bool has_pose_ = false;
  bool started_ = false;
  std::vector<Candidate> candidates_;
  bool index_dirty_ = true;
  ReflectorMap live_map_;
  std::vector<int> live_index_;  // live map index -> landmarks_ index
  std::unique_ptr<MapIndex> index_;
  std::unique_ptr<NavigationMatcher> matcher_;
};

SlamFrontEnd::SlamFrontEnd(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SlamFrontEnd::~SlamFrontEnd() = default;

StatusOr<std::unique_ptr<SlamFrontEnd>> SlamFrontEnd::Create(const LocalizerOptions& localizer,
                                                             const SlamOptions& options, const Mount& mount,
                                                             const Pose2& start) {
  Status s = localizer.Validate();
  if (!s.ok()) return s;
  s = options.Validate();
  if (!s.ok()) return s;
  if (!start.allFinite()) return Status::InvalidInput("survey: the start pose is not finite");
  return std::unique_ptr<SlamFrontEnd>(new SlamFrontEnd(std::make_unique<Impl>(localizer, options, mount, start)));
}

void SlamFrontEnd::BeginLog(std::vector<OdomSample> odometry) { impl_->BeginLog(std::move(odometry)); }
void SlamFrontEnd::ProcessScan(const Scan& scan) { impl_->ProcessScan(scan); }
void SlamFrontEnd::ProcessDetections(double t_end, const std::vector<Detection>& detections, const Scan* scan) {
  impl_->ProcessDetections(t_end, detections, scan);
}
void SlamFrontEnd::Finish() { impl_->Finish(); }
const std::vector<Landmark>& SlamFrontEnd::landmarks() const { return impl_->landmarks_; }
const std::vector<RejectedObject>& SlamFrontEnd::rejected() const { return impl_->rejected_; }
const std::vector<ClosureEvent>& SlamFrontEnd::closures() const { return impl_->closures_; }
const std::vector<TrackedScan>& SlamFrontEnd::track() const { return impl_->track_; }
int SlamFrontEnd::scans_skipped() const { return impl_->skipped_; }

Status SlamOptions::Validate() const {
  if (min_sightings < 2) return Status::InvalidInput("survey option min_sightings must be >= 2");
  if (bootstrap_landmarks < 0) return Status::InvalidInput("survey option bootstrap_landmarks must be >= 0");
  if (vanish_scans < 1 || closure_min_inliers < 3) {
    return Status::InvalidInput("survey options vanish_scans must be >= 1 and closure_min_inliers >= 3");
  }
  if (limit_growth_per_m < 0.0) return Status::InvalidInput("survey option limit_growth_per_m must be >= 0");
  for (double v : {candidate_gate, max_candidate_spread, max_candidate_drift, moving_distance, candidate_timeout, max_residual, vanish_max_range,
                   pass_margin, suspect_distance, closure_radius, merge_distance}) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      return Status::InvalidInput(
          "survey options candidate_gate, max_candidate_spread, max_candidate_drift, moving_distance, candidate_timeout, max_residual, vanish_max_range, "
          "pass_margin, suspect_distance, closure_radius, merge_distance must be > 0");
    }
  }
  if (min_baseline < 0.0 || closure_min_shift < 0.0) {
    return Status::InvalidInput("survey options min_baseline and closure_min_shift must be >= 0");
  }
  return Status::Ok();
}

}  // namespace reflo::survey
