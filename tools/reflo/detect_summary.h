// `reflo detect --summary`: what a site engineer checks on a new scanner or
// reflector type — the intensities of the background and of the candidate
// clusters, the threshold the extractor chose, detections per scan, why
// candidates were refused, the reflector radius the data suggest, and bright
// returns that the range window [min_range, max_range] hides.
#ifndef REFLO_TOOLS_DETECT_SUMMARY_H_
#define REFLO_TOOLS_DETECT_SUMMARY_H_

#include <array>
#include <string>
#include <vector>

#include "reflo/core/extractor_diagnostics.h"
#include "reflo/core/types.h"

namespace reflo::cli {

class DetectSummary {
 public:
  static constexpr int kBins = 24;  // octaves: 2 * kBins half-octave bins over [1, 2^24)

  // One scan: its returns in [min_range, max_range], the candidates the
  // extractor recorded and the threshold it used.
  void Add(const Scan& scan, double min_range, double max_range, const ExtractorDiagnostics& diag,
           double threshold);
  // The report; `map_radius` is the radius the extractor fitted with (m).
  std::string Text(double map_radius, bool automatic) const;

 private:
  static int BinOf(double intensity);
  std::array<long, 2 * kBins> background_{};  // half-octave bins over [1, 2^24)
  std::array<long, 2 * kBins> candidate_{};
  std::vector<double> thresholds_;
  std::vector<int> per_scan_;            // accepted detections of each scan
  std::array<long, 6> reasons_{};        // by RejectReason
  std::vector<double> radius_fits_;      // m, accepted detections with a fit
  // Returns at or above the scan's threshold outside [min_range, max_range]:
  // a reflector there is never a candidate, and nothing else would say why.
  long bright_outside_ = 0;
  long scans_with_bright_outside_ = 0;
  double brightest_outside_ = 0.0;        // intensity
  double brightest_outside_range_ = 0.0;  // m
  double min_range_ = 0.0, max_range_ = 0.0;  // m, the last scan's window
  std::vector<unsigned char> in_cluster_;  // scratch
};

}  // namespace reflo::cli

#endif  // REFLO_TOOLS_DETECT_SUMMARY_H_
