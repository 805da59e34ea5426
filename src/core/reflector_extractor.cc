#include "reflo/core/reflector_extractor.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "reflo/core/localizer.h"
#include "reflo/core/pose2.h"
#include "reflo/core/radius_fit.h"

namespace reflo {
namespace {

constexpr int kContextBeams = 2;  // neighbours either side that shape the Gaussian fit

std::string Num(double v) { return std::to_string(v); }

}  // namespace

const char* ToString(RejectReason reason) {
  switch (reason) {
    case RejectReason::kNone: return "";
    case RejectReason::kTooWide: return "too_wide";
    case RejectReason::kTooNarrow: return "too_narrow";
    case RejectReason::kShape: return "shape";
    case RejectReason::kNoCentre: return "no_centre";
    case RejectReason::kOverLimit: return "over_limit";
  }
  return "?";
}

Status ExtractorOptions::Validate() const {
  auto bad = [](const std::string& field, const std::string& rule, double v) {
    return Status::InvalidInput("extraction." + field + " must be " + rule + ", got " + Num(v));
  };
  if (!(min_range >= 0.0) || !std::isfinite(min_range)) return bad("min_range", ">= 0 m", min_range);
  if (!(max_range > min_range) || !std::isfinite(max_range))
    return bad("max_range", "finite and > min_range (m)", max_range);
  if (!(min_intensity >= 0.0) || !std::isfinite(min_intensity))
    return bad("min_intensity", ">= 0 (scanner units; 0: automatic)", min_intensity);
  if (Status st = auto_threshold.Validate(); !st.ok()) return st;
  if (!(reflector_radius > 0.0) || !(reflector_radius < 1.0))
    return bad("reflector_radius", "in (0, 1) m", reflector_radius);
  if (circle_iterations < 1 || circle_iterations > 50)
    return bad("circle_iterations", "in [1, 50]", circle_iterations);
  if (!(range_sigma > 0.0) || !(range_sigma < 1.0)) return bad("range_sigma", "in (0, 1) m", range_sigma);
  if (!(range_gate_sigmas >= 0.0) || !std::isfinite(range_gate_sigmas))
    return bad("range_gate_sigmas", ">= 0", range_gate_sigmas);
  if (!(valley_ratio > 0.0) || !(valley_ratio <= 1.0)) return bad("valley_ratio", "in (0, 1]", valley_ratio);
  if (!(max_extra_beams >= 0.0) || !std::isfinite(max_extra_beams))
    return bad("max_extra_beams", ">= 0 beams", max_extra_beams);
  if (!(min_width_fraction >= 0.0) || !(min_width_fraction <= 1.0))
    return bad("min_width_fraction", "in [0, 1]", min_width_fraction);
  if (min_shape_points < 3) return bad("min_shape_points", ">= 3", min_shape_points);
  if (!(max_fit_rms > 0.0) || !std::isfinite(max_fit_rms)) return bad("max_fit_rms", "> 0 m", max_fit_rms);
  if (!(edge_range_margin >= 0.0) || !std::isfinite(edge_range_margin))
    return bad("edge_range_margin", ">= 0 m", edge_range_margin);
  if (max_edge_beams < 0) return bad("max_edge_beams", ">= 0", max_edge_beams);
  if (!(min_angle_increment > 0.0) || !(max_angle_increment > min_angle_increment) ||
      !std::isfinite(max_angle_increment))
    return bad("min_angle_increment/max_angle_increment", "0 < min < max (rad)", min_angle_increment);
  if (max_detections < 1 || max_detections > 100000)
    return bad("max_detections", "in [1, 100000]", max_detections);
  return Status::Ok();
}

ReflectorExtractor::ReflectorExtractor(const ExtractorOptions& options)
    : options_(options),
      profile_(ProfileInfo(options.profile)),
      threshold_(options.auto_threshold, ProfileInfo(options.profile)) {
  centre_options_.method = options.centre_method;
  centre_options_.reflector_radius = options.reflector_radius;
  centre_options_.circle_iterations = options.circle_iterations;
  candidate_.reserve(8192);
  pieces_.reserve(1024);
  split_.reserve(1024);
  samples_.reserve(512);
}

ScanCheck ReflectorExtractor::CheckScan(const Scan& scan) const {
  const int n = scan.size();
  if (n == 0) return ScanCheck::kEmpty;
  if (static_cast<int>(scan.intensities.size()) != n) return ScanCheck::kSizeMismatch;
  const double inc = std::abs(scan.angle_increment);
  if (!std::isfinite(scan.angle_min) || !std::isfinite(scan.time_increment) || !std::isfinite(scan.stamp) ||
      !(inc >= options_.min_angle_increment) || !(inc <= options_.max_angle_increment))
    return ScanCheck::kBadGeometry;
  if (n * inc > 2.0 * kPi + 0.5 * inc) return ScanCheck::kBadGeometry;
  return ScanCheck::kOk;
}

// Largest range step between adjacent beams of one cylinder: eq. 4's
// D_k = tan(a/2) d sin(a) is the step of a surface normal to the beam, far
// below the noise; beams near a cylinder's edge step by up to R. Both are
// widened by the range noise.
// dk_factor = tan(a/2) sin(a) of the scan's increment a.
static double RangeGate(const ExtractorOptions& o, double range, double dk_factor) {
  return std::max(dk_factor * range, o.reflector_radius) + o.range_gate_sigmas * o.range_sigma;
}

void ReflectorExtractor::FindPieces(const Scan& scan, bool full_circle) {
  const int n = scan.size();
  pieces_.clear();
  start_ = 0;
  if (full_circle && candidate_[0] && candidate_[n - 1]) {
    // Begin the walk at a non-candidate so the cluster across the wrap is whole.
    const auto it = std::find(candidate_.begin(), candidate_.end(), 0);
    if (it != candidate_.end()) start_ = static_cast<int>(it - candidate_.begin());
  }
  const double a = std::abs(scan.angle_increment);
  const double dk_factor = std::tan(0.5 * a) * std::sin(a);
  bool in_run = false;
  double prev_range = 0.0;
  for (int u = 0; u < n; ++u) {
    const int k = BeamIndex(u, n);
    if (!candidate_[k]) {
      in_run = false;
      continue;
    }
    const double r = scan.ranges[k];
    if (!in_run || std::abs(r - prev_range) > RangeGate(options_, std::min(r, prev_range), dk_factor)) {
      Piece p;
      p.begin = u;
      p.end = u + 1;
      p.front_range = r;
      pieces_.push_back(p);
      in_run = true;
    } else {
      Piece& p = pieces_.back();
      p.end = u + 1;
      p.front_range = std::min(p.front_range, r);
    }
    prev_range = r;
  }
}

// A short piece touching a longer one and lying behind it is the longer
// piece's edge: beams whose footprint straddled the cylinder's silhouette.
void ReflectorExtractor::MarkEdgePieces() {
  const int m = static_cast<int>(pieces_.size());
  for (int i = 0; i < m; ++i) {
    Piece& p = pieces_[i];
    const int size = p.end - p.begin;
    if (size > options_.max_edge_beams) continue;
    for (int j : {i - 1, i + 1}) {
      if (j < 0 || j >= m) continue;
      const Piece& q = pieces_[j];
      const bool touching = q.end == p.begin || q.begin == p.end;
      if (touching && q.end - q.begin >= size && p.front_range > q.front_range) {
        p.edge = true;
        ++stats_.edge_pieces;
        break;
      }
    }
  }
}

// Cuts pieces where the intensity dips between two maxima by more than
// valley_ratio of the smaller one. Equal or rising tops (plateaus) never cut.
void ReflectorExtractor::SplitAtValleys(const Scan& scan) {
  const int n = scan.size();
  split_.clear();
  for (const Piece& p : pieces_) {
    if (p.edge) continue;
    int seg_begin = p.begin;
    double peak = scan.intensities[BeamIndex(p.begin, n)];
    int valley = -1;
    double valley_value = 0.0;
    for (int u = p.begin + 1; u < p.end; ++u) {
      const double I = scan.intensities[BeamIndex(u, n)];
      if (valley < 0) {
        if (I >= peak) {
          peak = I;
        } else {
          valley = u;
          valley_value = I;
        }
        continue;
      }
      if (I < valley_value) {
        valley = u;
        valley_value = I;
      } else if (valley_value < options_.valley_ratio * std::min(peak, I)) {
        // A second maximum rising out of a deep valley: a second reflector.
        Piece left;
        left.begin = seg_begin;
        left.end = valley;
        if (left.end > left.begin) split_.push_back(left);
        ++stats_.valley_splits;
        seg_begin = valley + 1;
        peak = I;
        valley = -1;
      } else if (I >= peak) {
        peak = I;  // shallow dip: the same maximum
        valley = -1;
      }
    }
    Piece last;
    last.begin = seg_begin;
    last.end = p.end;
    if (last.end > last.begin) split_.push_back(last);
  }
  for (Piece& p : split_) {
    p.front_range = 1e300;
    for (int u = p.begin; u < p.end; ++u)
      p.front_range = std::min(p.front_range, scan.ranges[BeamIndex(u, n)]);
  }
}

void ReflectorExtractor::EmitCluster(const Scan& scan, const Piece& piece,
                                     std::vector<Detection>* detections) {
  const int n = scan.size();
  const double inc = scan.angle_increment;
  const double R = options_.reflector_radius;
  const int width = piece.end - piece.begin;
  const double core_limit = piece.front_range + R + options_.edge_range_margin;
  int core = 0;
  for (int u = piece.begin; u < piece.end; ++u)
    if (scan.ranges[BeamIndex(u, n)] <= core_limit) ++core;

  // A cylinder of radius R whose front is at r subtends 2 asin(R / (r + R));
  // the beam's footprint widens it by footprint / r.
  const double r_front = std::max(piece.front_range, 1e-3);
  const double expected = 2.0 * std::asin(std::min(1.0, R / (piece.front_range + R))) / std::abs(inc);
  const double footprint_beams =
      (profile_.beam_exit_width / r_front + profile_.beam_divergence) / std::abs(inc);
  RejectReason reason = RejectReason::kNone;
  if (width > expected + options_.max_extra_beams + footprint_beams) {
    ++stats_.rejected_too_wide;
    reason = RejectReason::kTooWide;
  } else if (core < options_.min_width_fraction * expected) {
    ++stats_.rejected_too_narrow;
    reason = RejectReason::kTooNarrow;
  }
  if (reason != RejectReason::kNone && diag_ == nullptr) return;

  // Samples in walk order with continuous angles, plus context either side.
  const bool full_circle = std::abs(n * std::abs(inc) - 2.0 * kPi) <= 0.5 * std::abs(inc);
  int lo = piece.begin - kContextBeams, hi = piece.end + kContextBeams;  // [lo, hi)
  if (!full_circle || hi - lo > n) {
    lo = std::max(lo, 0);
    hi = std::min(hi, n);
  }
  samples_.clear();
  int peak = -1;
  double peak_intensity = -1.0;
  int core_with_range = 0;
  for (int u = lo; u < hi; ++u) {
    const int k = BeamIndex(u, n);
    BeamSample s;
    s.angle = scan.BeamAngle(start_) + u * inc;
    s.range = Scan::IsReturn(scan.ranges[k]) && std::isfinite(scan.ranges[k]) ? scan.ranges[k] : 0.0;
    const double I = scan.intensities[k];
    s.intensity = std::isfinite(I) && I > 0.0 ? I : 0.0;
    const bool in_piece = u >= piece.begin && u < piece.end;
    s.role = in_piece && s.range > 0.0 && s.range <= core_limit ? BeamSample::Role::kCore
                                                                : BeamSample::Role::kContext;
    if (s.role == BeamSample::Role::kCore) {
      ++core_with_range;
      if (s.intensity > peak_intensity) {
        peak_intensity = s.intensity;
        peak = static_cast<int>(samples_.size());
      }
    }
    samples_.push_back(s);
  }
  CentreEstimate est;
  const bool have_centre =
      peak >= 0 &&
      EstimateCentre(samples_.data(), static_cast<int>(samples_.size()), peak, centre_options_, &est) &&
      est.range > 0.0;
  if (reason == RejectReason::kNone) {
    if (!have_centre) {
      ++stats_.rejected_no_centre;
      reason = RejectReason::kNoCentre;
    } else if (core_with_range >= options_.min_shape_points && est.fit_rms > options_.max_fit_rms) {
      ++stats_.rejected_shape;
      reason = RejectReason::kShape;
    } else if (static_cast<int>(detections->size()) >= options_.max_detections) {
      ++stats_.dropped_over_limit;
      reason = RejectReason::kOverLimit;
    }
  }

  Detection d;
  d.first_beam = BeamIndex(piece.begin, n);
  d.num_beams = width;
  d.peak_intensity = peak_intensity;
  if (have_centre) {
    d.bearing = NormalizeAngle(est.bearing);
    d.range = est.range;
    d.p_lidar = Eigen::Vector2d(est.range * std::cos(d.bearing), est.range * std::sin(d.bearing));
    // Fractional beam index of the centre's bearing, back in scan order.
    double beam = start_ + (est.bearing - scan.BeamAngle(start_)) / inc;
    if (full_circle) beam = std::fmod(std::fmod(beam, n) + n, n);
    beam = std::clamp(beam, 0.0, static_cast<double>(n - 1));
    d.time = scan.stamp + beam * scan.time_increment;
    if (reason == RejectReason::kNone && (!d.p_lidar.allFinite() || !std::isfinite(d.time))) {
      ++stats_.rejected_no_centre;
      reason = RejectReason::kNoCentre;
    }
  }
  if (reason == RejectReason::kNone) {
    detections->push_back(d);
    ++stats_.detections;
  }
  if (diag_ != nullptr) Record(scan, piece, core_with_range, have_centre, est, d, peak_intensity, reason);
}

// Diagnostics only (never on the online path): the cluster as a CSV row,
// with a free-radius circle fit of its core points.
void ReflectorExtractor::Record(const Scan& scan, const Piece& piece, int core_points, bool have_centre,
                                const CentreEstimate& est, const Detection& d, double peak_intensity,
                                RejectReason reason) {
  CandidateRecord c;
  c.first_beam = d.first_beam;
  c.num_beams = d.num_beams;
  c.peak_intensity = std::max(peak_intensity, 0.0);
  c.reason = reason;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (have_centre) {
    c.time = d.time;
    c.range = d.range;
    c.bearing = d.bearing;
    c.p_lidar = d.p_lidar;
    c.fit_rms = est.fit_rms;
  } else {
    const int n = scan.size();
    const double mid = scan.BeamAngle(start_) + 0.5 * (piece.begin + piece.end - 1) * scan.angle_increment;
    c.bearing = NormalizeAngle(mid);
    c.range = piece.front_range + options_.reflector_radius;
    c.p_lidar = c.range * Eigen::Vector2d(std::cos(c.bearing), std::sin(c.bearing));
    c.time = scan.BeamTime(BeamIndex((piece.begin + piece.end) / 2, n));
    c.fit_rms = nan;
  }
  c.radius_fit = nan;
  if (have_centre && core_points >= options_.min_shape_points) {
    points_.clear();
    for (const BeamSample& s : samples_) {
      if (s.role == BeamSample::Role::kCore)
        points_.emplace_back(s.range * std::cos(s.angle), s.range * std::sin(s.angle));
    }
    CircleFit fit;
    const Eigen::Vector2d c0(est.range * std::cos(est.bearing), est.range * std::sin(est.bearing));
    if (FitCircleFreeRadius(points_.data(), static_cast<int>(points_.size()), c0, options_.reflector_radius,
                            &fit))
      c.radius_fit = fit.radius;
  }
  diag_->candidates.push_back(c);
}

void ReflectorExtractor::Extract(const Scan& scan, std::vector<Detection>* detections,
                                 ExtractorDiagnostics* diagnostics) {
  detections->clear();
  detections->reserve(options_.max_detections);
  if (diagnostics != nullptr) diagnostics->candidates.clear();
  stats_ = ExtractorStats();
  stats_.beams = scan.size();
  stats_.scan_check = CheckScan(scan);
  if (stats_.scan_check != ScanCheck::kOk) return;
  const double threshold = options_.min_intensity > 0.0
                               ? options_.min_intensity
                               : threshold_.Update(scan, options_.min_range, options_.max_range);
  stats_.threshold = threshold;

  const int n = scan.size();
  const double inc = std::abs(scan.angle_increment);
  const bool full_circle = std::abs(n * inc - 2.0 * kPi) <= 0.5 * inc;
  candidate_.assign(n, 0);
  // Branch-free (NaN fails every comparison, an infinite range or intensity
  // one bound): the same test as Scan::IsReturn && isfinite && in range, in a
  // loop the compiler can vectorize.
  const double lo = options_.min_range, hi = options_.max_range;
  constexpr double kMaxFinite = std::numeric_limits<double>::max();
  const double* ranges = scan.ranges.data();
  const double* intensities = scan.intensities.data();
  int candidates = 0;
  for (int k = 0; k < n; ++k) {
    const double r = ranges[k], I = intensities[k];
    const bool c = (r > 0.0) & (r < 1e30) & (r >= lo) & (r <= hi) & (I >= threshold) & (I <= kMaxFinite);
    candidate_[k] = c;
    candidates += c;
  }
  stats_.candidates = candidates;
  if (stats_.candidates == 0) return;
  diag_ = diagnostics;
  FindPieces(scan, full_circle);
  MarkEdgePieces();
  SplitAtValleys(scan);
  stats_.clusters = static_cast<int>(split_.size());
  for (const Piece& p : split_) EmitCluster(scan, p, detections);
  diag_ = nullptr;
}

}  // namespace reflo
