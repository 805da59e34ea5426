// Front end of the refinement (refinement-notes.md section 1, steps 1-2).
#include "reflo/refine/front_end.h"

#include <algorithm>
#include <cmath>

namespace reflo::refine {

namespace {

// sin(x)/x, smooth at 0.
double Sinc(double x) { return std::abs(x) < 1e-6 ? 1.0 - x * x / 6.0 : std::sin(x) / x; }

// Motion over tau seconds with a constant body-frame twist (vx, vy, omega).
Pose2 ConstantTwist(double vx, double vy, double omega, double tau) {
  const double th = omega * tau;
  const double k = tau * Sinc(th / 2.0);
  const double c = std::cos(th / 2.0), s = std::sin(th / 2.0);
  return Pose2(k * (c * vx - s * vy), k * (s * vx + c * vy), th);
}

// Linear interpolation of the odometry at time t (samples sorted, t inside).
OdomSample Interpolate(const std::vector<OdomSample>& odom, size_t i, double t) {
  const OdomSample& a = odom[i];
  const OdomSample& b = odom[i + 1];
  const double dt = b.stamp - a.stamp;
  const double w = dt > 0.0 ? (t - a.stamp) / dt : 0.0;
  return OdomSample{t, a.v + w * (b.v - a.v), a.omega + w * (b.omega - a.omega)};
}

}  // namespace

FrontEnd::FrontEnd(const LocalizerOptions& localizer_options, const ReflectorMap& nav_map,
                   const ReflectorMap* init_map, const Mount& mount, const FrontEndOptions& options)
    : localizer_options_(localizer_options), nav_map_(nav_map), init_map_(init_map), mount_(mount),
      options_(options) {}

FrontEnd::~FrontEnd() = default;

StatusOr<std::unique_ptr<FrontEnd>> FrontEnd::Create(const LocalizerOptions& localizer_options,
                                                     const ReflectorMap& nav_map, const ReflectorMap* init_map,
                                                     const Mount& mount, const FrontEndOptions& options) {
  Status s = options.Validate();
  if (!s.ok()) return s;
  // Validates the localizer options and the maps once, up front.
  auto probe = Localizer::Create(localizer_options, nav_map, init_map, mount.T_vehicle_lidar);
  if (!probe.ok()) return probe.status();
  return std::unique_ptr<FrontEnd>(new FrontEnd(localizer_options, nav_map, init_map, mount, options));
}

Status FrontEnd::BeginLog(std::vector<OdomSample> odometry) {
  if (in_log_) {
    Status s = EndLog();
    if (!s.ok()) return s;
  }
  auto localizer = Localizer::Create(localizer_options_, nav_map_, init_map_, mount_.T_vehicle_lidar);
  if (!localizer.ok()) return localizer.status();
  localizer_ = std::move(localizer.value());
  in_log_ = true;
  ++log_;
  data_.num_logs = log_ + 1;
  data_.outcomes.emplace_back();
  scan_index_ = 0;
  odometry_ = std::move(odometry);
  if (!odometry_.empty()) data_.has_odometry = true;
  odometry_fed_ = 0;
  track_.clear();
  pending_.clear();
  pending_beams_.clear();
  first_keyframe_of_log_ = data_.keyframes.size();
  has_last_keyframe_ = false;
  has_previous_ = false;
  return Status::Ok();
}

void FrontEnd::Process(const Scan& scan) {
  if (!in_log_) BeginLog({});
  const double end_time = scan.EndTime();
  while (odometry_fed_ < odometry_.size() && odometry_[odometry_fed_].stamp <= end_time) {
    localizer_->AddOdometry(odometry_[odometry_fed_++]);
  }
  const LocalizationResult& r = localizer_->Process(scan);
  ++data_.scans_processed;
  data_.outcomes.back().push_back(ScanOutcome{r.stamp, r.T_map_vehicle, r.status, r.rms, r.matched});
  ScanTrack track;
  track.stamp = r.stamp;
  track.localized = IsLocalized(r.status) && r.T_map_vehicle.allFinite();
  track.T_map_lidar = r.T_map_vehicle * mount_.T_vehicle_lidar;
  track_.push_back(track);
  const int this_scan = scan_index_++;
  if (!track.localized) {
    has_previous_ = false;
    return;
  }
  ++data_.scans_localized;

  double yaw_rate = 0.0;
  if (has_previous_ && r.stamp > previous_stamp_) {
    yaw_rate = std::abs(NormalizeAngle(r.T_map_vehicle.theta - previous_pose_.theta)) / (r.stamp - previous_stamp_);
  }
  has_previous_ = true;
  previous_pose_ = r.T_map_vehicle;
  previous_stamp_ = r.stamp;

  if (r.matched < options_.min_matched || r.detections == nullptr || r.associations == nullptr) return;
  bool keyframe = !has_last_keyframe_ || yaw_rate >= options_.turn_rate;
  if (!keyframe) {
    const double moved = (r.T_map_vehicle.translation() - last_keyframe_pose_.translation()).norm();
    const double turned = std::abs(NormalizeAngle(r.T_map_vehicle.theta - last_keyframe_pose_.theta));
    keyframe = moved >= options_.keyframe_distance || turned >= options_.keyframe_angle;
    if (!keyframe && options_.min_reflector_keyframes > 0 && r.matched <= options_.sparse_view_matched &&
        moved >= options_.min_keyframe_distance) {
      for (const Association& a : *r.associations) {
        auto it = keyframe_sightings_.find(a.map_id);
        if (it == keyframe_sightings_.end() || it->second < options_.min_reflector_keyframes) {
          keyframe = true;
          break;
        }
      }
    }
  }
  if (!keyframe) return;
  for (const Association& a : *r.associations) ++keyframe_sightings_[a.map_id];
  has_last_keyframe_ = true;
  last_keyframe_pose_ = r.T_map_vehicle;

  Keyframe kf;
  kf.log = log_;
  kf.scan = this_scan;
  kf.stamp = r.stamp;
  kf.T_map_vehicle = r.T_map_vehicle;
  data_.keyframes.push_back(kf);
  std::vector<int> id_of(r.detections->size(), -1);
  for (const Association& a : *r.associations) {
    if (a.detection >= 0 && a.detection < static_cast<int>(id_of.size())) id_of[a.detection] = a.map_id;
  }
  std::vector<PendingDetection> detections;
  detections.reserve(r.detections->size());
  const int n = scan.size();
  for (size_t d = 0; d < r.detections->size(); ++d) {
    const Detection& det = (*r.detections)[d];
    if (!std::isfinite(det.range) || !std::isfinite(det.bearing) || !(det.range > 0.0)) continue;
    PendingDetection p{det.range, det.bearing, det.time, id_of[d], static_cast<int>(pending_beams_.size()), 0};
    if (options_.keep_beams && n > 0) {
      // A cluster across the wrap of a full revolution continues at beam 0.
      for (int b = 0; b < det.num_beams; ++b) {
        const int k = (det.first_beam + b) % n;
        if (k < 0 || !Scan::IsReturn(scan.ranges[k])) continue;
        pending_beams_.push_back(PendingBeam{scan.BeamAngle(k), scan.BeamTime(k), scan.ranges[k]});
        ++p.num_beams;
      }
    }
    detections.push_back(p);
  }
  pending_.push_back(std::move(detections));
}

void FrontEnd::FinishKeyframes() {
  // The LiDAR's body-frame twist at each keyframe from the localized scans
  // around it; it places each detection at its own beam time.
  size_t lo = 0;
  for (size_t k = first_keyframe_of_log_; k < data_.keyframes.size(); ++k) {
    const Keyframe& kf = data_.keyframes[k];
    const double t0 = kf.stamp - options_.velocity_window, t1 = kf.stamp + options_.velocity_window;
    while (lo < track_.size() && track_[lo].stamp < t0) ++lo;
    int first = -1, last = -1;
    for (size_t i = lo; i < track_.size() && track_[i].stamp <= t1; ++i) {
      if (!track_[i].localized) continue;
      if (first < 0) first = static_cast<int>(i);
      last = static_cast<int>(i);
    }
    double vx = 0.0, vy = 0.0, omega = 0.0;
    if (first >= 0 && last > first) {
      const double dt = track_[last].stamp - track_[first].stamp;
      const Pose2 delta = track_[first].T_map_lidar.inverse() * track_[last].T_map_lidar;
      omega = delta.theta / dt;
      const double half = delta.theta / 2.0;
      const double k_inv = 1.0 / (dt * Sinc(half));
      const double c = std::cos(half), s = std::sin(half);
      vx = k_inv * (c * delta.x + s * delta.y);
      vy = k_inv * (-s * delta.x + c * delta.y);
    }
    for (const PendingDetection& p : pending_[k - first_keyframe_of_log_]) {
      Observation o;
      o.keyframe = static_cast<int>(k);
      o.range = p.range;
      o.bearing = p.bearing;
      o.map_id = p.map_id;
      o.lidar_motion = ConstantTwist(vx, vy, omega, p.time - kf.stamp);
      o.first_beam = static_cast<int>(data_.beams.size());
      o.num_beams = p.num_beams;
      for (int b = p.first_beam; b < p.first_beam + p.num_beams; ++b) {
        const PendingBeam& pb = pending_beams_[b];
        const Pose2 motion = ConstantTwist(vx, vy, omega, pb.time - kf.stamp);
        data_.beams.push_back(Beam{static_cast<float>(motion.x), static_cast<float>(motion.y),
                                   static_cast<float>(motion.theta + pb.angle), static_cast<float>(pb.range)});
      }
      data_.observations.push_back(o);
    }
  }
  pending_.clear();
  pending_beams_.clear();
  pending_beams_.shrink_to_fit();
}

void FrontEnd::FinishOdometry() {
  if (odometry_.size() < 2) return;
  for (size_t k = first_keyframe_of_log_ + 1; k < data_.keyframes.size(); ++k) {
    Keyframe& kf = data_.keyframes[k];
    const double t0 = data_.keyframes[k - 1].stamp, t1 = kf.stamp;
    // Samples must bracket the interval closely.
    auto it = std::upper_bound(odometry_.begin(), odometry_.end(), t0,
                               [](double t, const OdomSample& s) { return t < s.stamp; });
    if (it == odometry_.begin() || it == odometry_.end()) continue;
    size_t i = static_cast<size_t>(it - odometry_.begin()) - 1;
    if (t0 - odometry_[i].stamp > options_.odometry_max_gap) continue;
    double x = 0.0, y = 0.0, th = 0.0, dist = 0.0, t = t0;
    bool covered = true;
    while (t < t1) {
      if (i + 1 >= odometry_.size()) {
        covered = false;
        break;
      }
      if (odometry_[i + 1].stamp - odometry_[i].stamp > options_.odometry_max_gap) {
        covered = false;
        break;
      }
      const double t_next = std::min(t1, odometry_[i + 1].stamp);
      const double dt = t_next - t;
      const OdomSample mid = Interpolate(odometry_, i, 0.5 * (t + t_next));
      // Midpoint rule on the arc.
      const double h = th + 0.5 * mid.omega * dt;
      x += mid.v * dt * std::cos(h);
      y += mid.v * dt * std::sin(h);
      th += mid.omega * dt;
      dist += std::abs(mid.v) * dt;
      t = t_next;
      if (t_next >= odometry_[i + 1].stamp) ++i;
    }
    if (!covered) continue;
    kf.has_odometry = true;
    kf.odometry_delta = Pose2(x, y, th);
    kf.odometry_distance = dist;
  }
}

Status FrontEnd::EndLog() {
  if (!in_log_) return Status::Ok();
  FinishKeyframes();
  FinishOdometry();
  in_log_ = false;
  track_.clear();
  return Status::Ok();
}

}  // namespace reflo::refine
