#include "reflo/core/intensity_threshold.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

namespace reflo {

Status IntensityThresholdOptions::Validate() const {
  auto bad = [](const std::string& field, const std::string& rule, double v) {
    return Status::InvalidInput("extraction.auto_" + field + " must be " + rule + ", got " + std::to_string(v));
  };
  if (!(quantile > 0.0) || !(quantile < 1.0)) return bad("quantile", "in (0, 1)", quantile);
  if (!(factor > 1.0) || !std::isfinite(factor)) return bad("factor", "finite and > 1", factor);
  if (!(memory_scans >= 1.0) || !std::isfinite(memory_scans))
    return bad("memory_scans", "finite and >= 1 (scans)", memory_scans);
  if (!(min_returns >= 0.0) || !(min_returns <= 1.0)) return bad("min_returns", "in [0, 1]", min_returns);
  if (!(tail_fraction > 0.0) || !(tail_fraction < 1.0)) return bad("tail_fraction", "in (0, 1)", tail_fraction);
  return Status::Ok();
}

IntensityThreshold::IntensityThreshold(const IntensityThresholdOptions& options,
                                       const ScannerProfileInfo& profile)
    : options_(options),
      fallback_(profile.fallback_threshold),
      ceiling_(profile.full_scale > 0.0 ? 0.9 * profile.full_scale : 0.0),
      decay_(1.0 - 1.0 / options.memory_scans) {
  state_.threshold = fallback_;
}

int IntensityThreshold::BinOf(double intensity) {
  if (!(intensity >= 1.0)) return 0;
  if (!(intensity < static_cast<double>(1 << kOctaves))) return kBins - 1;
  // Octave = the binary exponent, sub-bin = the mantissa's top 4 bits (16 linear
  // sub-bins of [1, 2)): read from the bits, no libm call per beam.
  static_assert(kBinsPerOctave == 16, "sub-bins are the mantissa's top 4 bits");
  uint64_t bits = 0;
  std::memcpy(&bits, &intensity, sizeof bits);
  const int octave = static_cast<int>((bits >> 52) & 0x7ff) - 1023;
  const int sub = static_cast<int>((bits >> 48) & 0xf);
  return octave * kBinsPerOctave + sub;
}

double IntensityThreshold::BinLow(int bin) {
  const int octave = bin / kBinsPerOctave, sub = bin % kBinsPerOctave;
  return std::ldexp(1.0 + static_cast<double>(sub) / kBinsPerOctave, octave);
}

double IntensityThreshold::Quantile(double q) const {
  const double target = q * total_;
  double acc = 0.0;
  for (int b = 0; b < kBins; ++b) {
    if (hist_[b] <= 0.0) continue;
    if (acc + hist_[b] >= target) {
      const double f = (target - acc) / hist_[b];  // linear inside the bin
      const double hi = b + 1 < kBins ? BinLow(b + 1) : 2.0 * BinLow(b);
      return BinLow(b) + f * (hi - BinLow(b));
    }
    acc += hist_[b];
  }
  return BinLow(kBins - 1);
}

double IntensityThreshold::Update(const Scan& scan, double min_range, double max_range) {
  const int n = std::min(scan.size(), static_cast<int>(scan.intensities.size()));
  // One pass into this scan's own counts; they join the pool only if the scan has background.
  // One slot past the bins takes the beams that do not count, so the loop has
  // no branch to mispredict on a scan's mix of returns and misses.
  std::array<int, kBins + 1> counts{};
  int returns = 0;
  double brightest = 0.0;
  const double* ranges = scan.ranges.data();
  const double* intensities = scan.intensities.data();
  constexpr double kMaxFinite = std::numeric_limits<double>::max();
  for (int k = 0; k < n; ++k) {
    const double r = ranges[k], I = intensities[k];
    // Scan::IsReturn, in range, and a finite intensity; NaN fails every comparison.
    const bool use = (r > 0.0) & (r < 1e30) & (r >= min_range) & (r <= max_range) & (I >= -kMaxFinite) &
                     (I <= kMaxFinite);
    returns += use;
    brightest = use && I > brightest ? I : brightest;
    ++counts[use ? BinOf(I) : kBins];
  }
  state_.scan_counted = n > 0 && returns > 0 && returns >= options_.min_returns * n;
  if (state_.scan_counted) {
    for (int b = 0; b < kBins; ++b) hist_[b] = hist_[b] * decay_ + counts[b];
    total_ = total_ * decay_ + returns;
  }
  if (total_ > 0.0) {
    state_.background_level = Quantile(options_.quantile);
    state_.threshold = options_.factor * state_.background_level;
    state_.from_background = true;
  } else {
    state_.threshold = std::max(fallback_, options_.tail_fraction * brightest);
    state_.from_background = false;
  }
  if (ceiling_ > 0.0) state_.threshold = std::min(state_.threshold, ceiling_);
  return state_.threshold;
}

}  // namespace reflo
