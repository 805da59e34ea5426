// The localizer's per-scan state machine:
//   not localized (0) --init locks--> tracking (1/2/3, 4 on a missed scan)
//   tracking --max_consecutive_failures misses--> lost (5) --init locks--> tracking
#include "reflo/core/localizer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/LU>

#include "reflo/core/initializer.h"
#include "reflo/core/map_index.h"
#include "reflo/core/matcher.h"
#include "reflo/core/motion_model.h"
#include "reflo/core/pose_solver.h"
#include "reflo/core/reflector_extractor.h"

namespace reflo {
namespace {

// Matched reflectors closer together than this (RMS about their centroid / line) are degenerate, m.
constexpr double kMinSpread = 0.05;

enum class TrackState { kUninitialized, kTracking, kLost };

Status CheckMap(const ReflectorMap& map, const char* what) {
  if (map.reflectors.size() < 3) {
    return Status::InvalidInput(std::string(what) + " has " + std::to_string(map.reflectors.size()) +
                                " reflectors; at least 3 are needed");
  }
  for (const Reflector& r : map.reflectors) {
    if (!r.position.allFinite()) {
      return Status::InvalidInput(std::string(what) + ": reflector " + std::to_string(r.id) +
                                  " has a non-finite position");
    }
  }
  return Status::Ok();
}

// Covariance of T_map_vehicle = T_map_lidar * T_lidar_vehicle from that of T_map_lidar.
Eigen::Matrix3d VehicleCovariance(const Eigen::Matrix3d& cov_lidar, const Pose2& T_map_lidar,
                                  const Pose2& T_lidar_vehicle) {
  const double c = std::cos(T_map_lidar.theta), s = std::sin(T_map_lidar.theta);
  const double a = T_lidar_vehicle.x, b = T_lidar_vehicle.y;
  Eigen::Matrix3d J = Eigen::Matrix3d::Identity();
  J(0, 2) = -s * a - c * b;
  J(1, 2) = c * a - s * b;
  return J * cov_lidar * J.transpose();
}

class LocalizerImpl final : public Localizer {
 public:
  LocalizerImpl(const LocalizerOptions& options, const ReflectorMap& nav_map, const ReflectorMap* init_map,
                const Pose2& T_vehicle_lidar)
      : options_(options),
        nav_map_(nav_map),
        T_vehicle_lidar_(T_vehicle_lidar),
        T_lidar_vehicle_(T_vehicle_lidar.inverse()),
        nav_index_(nav_map_, options.matching.grid_cell),
        matcher_(options.matching, &nav_index_, options.extraction.max_detections),
        initializer_(options.init, init_map ? *init_map : nav_map_, options.matching.grid_cell),
        global_initializer_(init_map ? std::make_unique<Initializer>(options.init, nav_map_, options.matching.grid_cell)
                                     : nullptr),
        extractor_(options.extraction),
        motion_(options.motion),
        has_init_map_(init_map != nullptr) {
    const int n = options.extraction.max_detections;
    detections_.reserve(n);
    associations_.reserve(n);
    points_.reserve(n);
    matches_.reserve(n);
    pairs_.reserve(n);
    observations_.reserve(n);
    matched_points_.reserve(n);
    result_.detections = &detections_;
    result_.associations = &associations_;
  }

  const LocalizationResult& Process(const Scan& scan) override {
    const double end = scan.EndTime();
    // A scan without a usable clock keeps the previous stamp: never a NaN in the output.
    const double stamp = std::isfinite(end) ? end : result_.stamp;
    extractor_.Extract(scan, &detections_);
    beam_step_ = std::isfinite(scan.angle_increment) ? std::abs(scan.angle_increment) : 0.0;
    associations_.clear();
    result_.stamp = stamp;
    result_.detected = static_cast<int>(detections_.size());
    result_.matched = 0;
    result_.rms = 0.0;
    result_.has_covariance = false;
    result_.covariance.setZero();
    result_.geometry = Geometry::kCoincident;
    if (state_ == TrackState::kTracking) {
      Track(stamp);
    } else {
      Initialize(stamp);
    }
    if (!result_.T_map_vehicle.allFinite()) {  // defensive: a solver must never leak a NaN
      result_.T_map_vehicle = motion_.has_pose() ? motion_.last_pose() : Pose2();
      result_.status = state_ == TrackState::kUninitialized ? NavStatus::kNotLocalized : NavStatus::kMismatch;
    }
    return result_;
  }

  void AddOdometry(const OdomSample& sample) override { motion_.AddOdometry(sample); }

  void SetPose(const Pose2& T_map_vehicle, double stamp) override {
    if (!T_map_vehicle.allFinite() || !std::isfinite(stamp)) return;
    lost_tentative_ = false;
    motion_.Reset();
    motion_.AddPose(stamp, T_map_vehicle);
    state_ = TrackState::kTracking;
    failures_ = 0;
  }

  void RequestReinitialization() override {
    lost_tentative_ = false;
    motion_.Reset();
    state_ = TrackState::kUninitialized;
    failures_ = 0;
  }

 private:
  void Track(double stamp) {
    const double dt = std::max(0.0, stamp - motion_.last_stamp());
    const Pose2 T_pred = motion_.Predict(stamp);
    const Eigen::Vector3d twist = motion_.Twist(stamp);
    points_.clear();
    for (const Detection& d : detections_) {
      points_.push_back(options_.motion.deskew == DeskewMode::kPerBeam
                            ? DeskewToEnd(d.p_lidar, d.time, stamp, twist, T_vehicle_lidar_)
                            : d.p_lidar);
    }
    // The prediction's uncertainty grows with every missed scan and with long gaps.
    const double inflation = (1.0 + failures_) * std::max(1.0, dt / 0.1);
    Pose2 T_map_vehicle;
    bool ok = Solve(T_pred * T_vehicle_lidar_, inflation, &T_map_vehicle);
    if (ok) {
      const double dtrans = (T_map_vehicle.translation() - T_pred.translation()).norm();
      const double drot = std::abs(NormalizeAngle(T_map_vehicle.theta - T_pred.theta));
      const bool jump = dtrans > options_.motion.max_speed * dt + options_.motion.jump_slack_translation ||
                        drot > options_.motion.max_yaw_rate * dt + options_.motion.jump_slack_rotation;
      ok = !jump;
    }
    if (ok) {
      Accept(stamp, T_map_vehicle);
      return;
    }
    ++failures_;
    result_.T_map_vehicle = T_pred;
    result_.velocity = twist;
    if (failures_ >= options_.status.max_consecutive_failures) {
      state_ = TrackState::kLost;
      lost_pose_ = T_pred;
      motion_.Reset();  // a stale velocity must not de-skew the re-initialization
      result_.status = NavStatus::kFailure;
    } else {
      result_.status = NavStatus::kMismatch;
    }
  }

  void Initialize(double stamp) {
    // Only odometry knows the motion here (the pose history is empty).
    const Eigen::Vector3d twist = motion_.Twist(stamp);
    points_.clear();
    for (const Detection& d : detections_) {
      points_.push_back(options_.motion.deskew == DeskewMode::kPerBeam
                            ? DeskewToEnd(d.p_lidar, d.time, stamp, twist, T_vehicle_lidar_)
                            : d.p_lidar);
    }
    // First initialization: the initialization map (SORLA's workflow), then the
    // whole navigation map. Lost: the whole navigation map (global).
    InitResult init;
    bool from_init_map = false;
    if (state_ == TrackState::kUninitialized || !global_initializer_) {
      init = initializer_.Run(points_);
      from_init_map = has_init_map_;
    }
    if (init.outcome != InitOutcome::kLocked && global_initializer_) {
      init = global_initializer_->Run(points_);
      from_init_map = false;
    }
    last_init_ = init.outcome;
    if (init.outcome == InitOutcome::kLocked) {
      Pose2 T_map_vehicle;
      bool ok = Solve(init.T_map_lidar, 1.0, &T_map_vehicle);
      if (!ok && from_init_map && init.rms <= options_.status.normal_rms) {
        // A separate initialization map whose reflectors the navigation map
        // does not hold: the initialization fit is the fix.
        T_map_vehicle = init.T_map_lidar * T_lidar_vehicle_;
        result_.matched = init.inliers;
        result_.rms = init.rms;
        result_.geometry = Geometry::kGood;
        ok = true;
      }
      if (ok) {
        motion_.Reset();
        failures_ = 0;
        lost_tentative_ = state_ == TrackState::kLost;
        state_ = TrackState::kTracking;
        Accept(stamp, T_map_vehicle);
        return;
      }
    }
    result_.matched = 0;
    result_.rms = 0.0;
    associations_.clear();
    result_.velocity.setZero();
    if (state_ == TrackState::kLost) {
      result_.status = NavStatus::kFailure;
      result_.T_map_vehicle = lost_pose_;
    } else {
      result_.status = NavStatus::kNotLocalized;
      result_.T_map_vehicle = Pose2();
    }
  }

  void Accept(double stamp, const Pose2& T_map_vehicle) {
    const bool tentative = !motion_.HasVelocity(stamp) && result_.rms > options_.init.max_tentative_rms;
    const NavStatus before = state_ == TrackState::kLost || lost_tentative_ ? NavStatus::kFailure
                                                                            : NavStatus::kNotLocalized;
    motion_.AddPose(stamp, T_map_vehicle);
    failures_ = 0;
    result_.T_map_vehicle = T_map_vehicle;
    result_.velocity = motion_.Twist(stamp);
    const StatusOptions& s = options_.status;
    NavStatus status = result_.rms <= s.excellent_rms ? NavStatus::kExcellent
                       : result_.rms <= s.good_rms    ? NavStatus::kGood
                                                      : NavStatus::kNormal;
    if (result_.geometry == Geometry::kCollinear) status = NavStatus::kNormal;
    result_.status = tentative ? before : status;
    lost_tentative_ = tentative && before == NavStatus::kFailure;
  }

  // Associates points_ around the LiDAR pose guess, solves, fills the result's
  // matched/rms/covariance/associations. False when there is no acceptable fix.
  bool Solve(const Pose2& T_guess, double inflation, Pose2* T_map_vehicle) {
    Pose2 T = T_guess;
    double rms = 0.0;
    for (int it = 0; it < options_.matching.iterations; ++it) {
      matcher_.Associate(points_, T, it == 0 ? inflation : 1.0, &matches_);
      if (static_cast<int>(matches_.size()) < options_.matching.min_matched) return false;
      pairs_.clear();
      for (const Match& m : matches_) pairs_.push_back(PointPair{points_[m.detection], nav_index_.point(m.map_index), 1.0});
      Pose2 T_new = T;
      if (SolveRigid2D(pairs_.data(), static_cast<int>(pairs_.size()), &T_new, &rms) != SolveStatus::kOk) return false;
      T = T_new;
    }
    // Drop the worst match while its residual is implausible and enough remain.
    for (int k = 0; k < options_.matching.max_outliers &&
                    static_cast<int>(matches_.size()) > options_.matching.min_matched;
         ++k) {
      int worst = -1;
      double worst_residual = options_.matching.outlier_residual;
      for (size_t j = 0; j < matches_.size(); ++j) {
        const double res = (T * points_[matches_[j].detection] - nav_index_.point(matches_[j].map_index)).norm();
        if (res > worst_residual) {
          worst_residual = res;
          worst = static_cast<int>(j);
        }
      }
      if (worst < 0) break;
      matches_.erase(matches_.begin() + worst);
      pairs_.clear();
      for (const Match& m : matches_) pairs_.push_back(PointPair{points_[m.detection], nav_index_.point(m.map_index), 1.0});
      Pose2 T_new = T;
      if (SolveRigid2D(pairs_.data(), static_cast<int>(pairs_.size()), &T_new, &rms) != SolveStatus::kOk) return false;
      T = T_new;
    }
    matched_points_.clear();
    for (const Match& m : matches_) matched_points_.push_back(nav_index_.point(m.map_index));
    const Geometry geometry = ClassifyGeometry(matched_points_.data(), static_cast<int>(matched_points_.size()), kMinSpread);
    if (geometry == Geometry::kCoincident || geometry == Geometry::kTwoPoints) return false;
    if (options_.solve.method == SolveMethod::kSvdGaussNewton) {
      observations_.clear();
      for (const Match& m : matches_) {
        const Eigen::Vector2d& p = points_[m.detection];
        observations_.push_back(RangeBearing{nav_index_.point(m.map_index), p.norm(), std::atan2(p.y(), p.x())});
      }
      Pose2 T_gn = T;
      Eigen::Matrix3d cov;
      double rms_gn = 0.0;
      if (RefinePoseRangeBearing(observations_.data(), static_cast<int>(observations_.size()), options_.refinement,
                                 &T_gn, &cov, &rms_gn) == SolveStatus::kOk &&
          T_gn.allFinite() && cov.allFinite()) {
        T = T_gn;
        rms = rms_gn;
        result_.has_covariance = true;
        result_.covariance = VehicleCovariance(cov, T, T_lidar_vehicle_);
        if (!(PositionSigma(T, rms) <= options_.status.max_position_sigma)) return false;
      }
    }
    if (!(rms <= options_.status.normal_rms) || !T.allFinite()) return false;
    associations_.clear();
    for (const Match& m : matches_) {
      Association a;
      a.detection = m.detection;
      a.map_index = m.map_index;
      a.map_id = nav_map_.reflectors[m.map_index].id;
      a.residual = (T * points_[m.detection] - nav_index_.point(m.map_index)).norm();
      associations_.push_back(a);
    }
    result_.matched = static_cast<int>(matches_.size());
    result_.rms = rms;
    result_.geometry = geometry;
    *T_map_vehicle = T * T_lidar_vehicle_;
    return true;
  }

  // Position 1-sigma of the LiDAR for the matched observations, m. Unlike the
  // Gauss-Newton covariance it gives each detection its own bearing noise: a
  // reflector only one or two beams wide has its bearing quantised to the beam
  // (uniform over a step: step / sqrt(12)) and its range by the radius. Residuals larger than the range
  // noise scale it up.
  double PositionSigma(const Pose2& T_map_lidar, double rms) const {
    Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
    GaussNewtonOptions gn = options_.refinement;
    for (size_t k = 0; k < matches_.size(); ++k) {
      const Detection& d = detections_[matches_[k].detection];
      const double quantisation = beam_step_ / std::sqrt(12.0) / std::max(1, d.num_beams);
      gn.sigma_bearing = std::hypot(options_.refinement.sigma_bearing, quantisation);
      // With one or two beams the hit point may lie anywhere on the front of
      // the cylinder, so the radius compensation is uncertain by ~R/2.
      gn.sigma_range = d.num_beams <= 2 ? std::hypot(options_.refinement.sigma_range, 0.5 * reflector_radius_)
                                        : options_.refinement.sigma_range;
      Eigen::Vector2d r;
      Eigen::Matrix<double, 2, 3> J;
      if (RangeBearingResidual(observations_[k], T_map_lidar, gn, &r, &J)) info += J.transpose() * J;
    }
    const Eigen::Matrix2d cov_xy = info.inverse().topLeftCorner<2, 2>();
    const double scale = std::max(1.0, rms / options_.refinement.sigma_range);
    const double sigma = std::sqrt(std::max(0.0, cov_xy.trace())) * scale;
    return std::isfinite(sigma) ? sigma : std::numeric_limits<double>::infinity();
  }

  const LocalizerOptions options_;
  const ReflectorMap nav_map_;
  const Pose2 T_vehicle_lidar_;
  const Pose2 T_lidar_vehicle_;
  MapIndex nav_index_;
  NavigationMatcher matcher_;
  Initializer initializer_;                          // the initialization map (or the navigation map)
  std::unique_ptr<Initializer> global_initializer_;  // the whole navigation map, when an init map is separate
  ReflectorExtractor extractor_;
  MotionModel motion_;
  const bool has_init_map_;
  TrackState state_ = TrackState::kUninitialized;
  int failures_ = 0;
  bool lost_tentative_ = false;  // tracking again after status 5, but not confirmed yet
  double beam_step_ = 0.0;  // rad, |angle_increment| of the current scan
  const double reflector_radius_ = options_.extraction.reflector_radius;  // m
  Pose2 lost_pose_;
  InitOutcome last_init_ = InitOutcome::kNoHypothesis;
  LocalizationResult result_;
  std::vector<Detection> detections_;
  std::vector<Association> associations_;
  std::vector<Eigen::Vector2d> points_;  // detections in the LiDAR frame at the scan end
  std::vector<Match> matches_;
  std::vector<PointPair> pairs_;
  std::vector<RangeBearing> observations_;
  std::vector<Eigen::Vector2d> matched_points_;
};

}  // namespace

StatusOr<std::unique_ptr<Localizer>> Localizer::Create(const LocalizerOptions& options, const ReflectorMap& nav_map,
                                                       const ReflectorMap* init_map, const Pose2& T_vehicle_lidar) {
  Status s = options.Validate();
  if (!s.ok()) return s;
  s = CheckMap(nav_map, "navigation map");
  if (!s.ok()) return s;
  if (init_map) {
    s = CheckMap(*init_map, "initialization map");
    if (!s.ok()) return s;
  }
  if (!T_vehicle_lidar.allFinite()) return Status::InvalidInput("the LiDAR mount pose is not finite");
  LocalizerOptions effective = options;
  // The map describes the physical cylinders: its radius is the one the extractor must fit.
  if (nav_map.reflector_radius > 0.0 && std::isfinite(nav_map.reflector_radius)) {
    effective.extraction.reflector_radius = nav_map.reflector_radius;
  }
  return std::unique_ptr<Localizer>(new LocalizerImpl(effective, nav_map, init_map, T_vehicle_lidar));
}

}  // namespace reflo
