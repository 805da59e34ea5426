#include "detect_summary.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace reflo::cli {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

std::string Format(const char* fmt, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, a, b, c, d);
  return buf;
}

}  // namespace

int DetectSummary::BinOf(double intensity) {
  if (!(intensity >= 1.0)) return 0;
  const int b = static_cast<int>(std::floor(2.0 * std::log2(intensity)));
  return std::clamp(b, 0, 2 * kBins - 1);
}

void DetectSummary::Add(const Scan& scan, double min_range, double max_range, const ExtractorDiagnostics& diag,
                        double threshold) {
  const int n = scan.size();
  in_cluster_.assign(n, 0);
  int accepted = 0;
  for (const CandidateRecord& c : diag.candidates) {
    for (int j = 0; j < c.num_beams; ++j) in_cluster_[(c.first_beam + j) % std::max(n, 1)] = 1;
    ++reasons_[static_cast<int>(c.reason)];
    if (c.accepted()) {
      ++accepted;
      if (std::isfinite(c.radius_fit)) radius_fits_.push_back(c.radius_fit);
    }
  }
  bool bright_outside = false;
  for (int k = 0; k < n && k < static_cast<int>(scan.intensities.size()); ++k) {
    const double r = scan.ranges[k];
    const double intensity = scan.intensities[k];
    if (!Scan::IsReturn(r) || !std::isfinite(intensity)) continue;
    if (r < min_range || r > max_range) {
      if (intensity >= threshold) {
        bright_outside = true;
        ++bright_outside_;
        if (intensity > brightest_outside_) {
          brightest_outside_ = intensity;
          brightest_outside_range_ = r;
        }
      }
      continue;
    }
    (in_cluster_[k] ? candidate_ : background_)[BinOf(intensity)]++;
  }
  if (bright_outside) ++scans_with_bright_outside_;
  min_range_ = min_range;
  max_range_ = max_range;
  thresholds_.push_back(threshold);
  per_scan_.push_back(accepted);
}

std::string DetectSummary::Text(double map_radius, bool automatic) const {
  std::string out;
  const long scans = static_cast<long>(per_scan_.size());
  out += "scans: " + std::to_string(scans) + "\n";
  if (scans == 0) return out;
  std::vector<double> t = thresholds_;
  std::sort(t.begin(), t.end());
  out += std::string("threshold (") + (automatic ? "automatic" : "fixed, extraction.min_intensity") +
         Format("): first %.0f, median %.0f, min %.0f, max %.0f\n", thresholds_.front(), Median(t), t.front(),
                t.back());

  out += "intensity histogram (returns in range; candidate = beams of the clusters that reached the shape gates):\n";
  out += "  from        to  background   candidate\n";
  int lo = 2 * kBins, hi = -1;
  for (int b = 0; b < 2 * kBins; ++b) {
    if (background_[b] + candidate_[b] == 0) continue;
    lo = std::min(lo, b);
    hi = std::max(hi, b);
  }
  for (int b = lo; b <= hi; ++b) {
    const double from = std::pow(2.0, b / 2.0), to = std::pow(2.0, (b + 1) / 2.0);
    const bool has_threshold = !t.empty() && Median(t) >= from && Median(t) < to;
    out += Format("%6.0f %9.0f %11.0f %11.0f", from, to, static_cast<double>(background_[b]),
                  static_cast<double>(candidate_[b]));
    out += has_threshold ? "  <- median threshold\n" : "\n";
  }

  int max_count = 0;
  for (int c : per_scan_) max_count = std::max(max_count, c);
  out += "detections per scan:";
  for (int k = 0; k <= std::min(max_count, 5); ++k) {
    long count = 0;
    for (int c : per_scan_) count += (k < 5 ? c == k : c >= 5) ? 1 : 0;
    out += Format(k < 5 ? " %.0f: %.0f scans" : " >=%.0f: %.0f scans", k, static_cast<double>(count));
    out += k < std::min(max_count, 5) ? "," : "\n";
  }
  out += "candidates:";
  for (RejectReason r : {RejectReason::kNone, RejectReason::kTooWide, RejectReason::kTooNarrow, RejectReason::kShape,
                         RejectReason::kNoCentre, RejectReason::kOverLimit}) {
    out += std::string(" ") + (r == RejectReason::kNone ? "accepted" : ToString(r)) + " " +
           std::to_string(reasons_[static_cast<int>(r)]);
  }
  out += "\n";
  if (!radius_fits_.empty()) {
    const double est = Median(radius_fits_);
    out += Format("reflector radius: configured %.1f mm, fitted from the data %.1f mm (median of %.0f detections)",
                  1000.0 * map_radius, 1000.0 * est, static_cast<double>(radius_fits_.size()));
    out += std::abs(est - map_radius) > 0.003
               ? " -- differs by more than 3 mm: check the map's radius (extraction.reflector_radius)\n"
               : "\n";
  }
  if (bright_outside_ > 0) {
    out += Format("outside the range window [%.2f, %.1f] m: %.0f returns at or above the threshold in %.0f scans",
                  min_range_, max_range_, static_cast<double>(bright_outside_),
                  static_cast<double>(scans_with_bright_outside_));
    out += Format(", the brightest %.0f at %.3f m -- not detected there (extraction.min_range, extraction.max_range)\n",
                  brightest_outside_, brightest_outside_range_);
  }
  return out;
}

}  // namespace reflo::cli
