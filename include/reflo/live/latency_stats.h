// Latency samples of one reporting period: median, 99th percentile, maximum.
#ifndef REFLO_LIVE_LATENCY_STATS_H_
#define REFLO_LIVE_LATENCY_STATS_H_

#include <cstddef>
#include <vector>

namespace reflo::live {

struct LatencySummary {
  size_t count = 0;
  double median_s = 0.0;
  double p99_s = 0.0;
  double max_s = 0.0;
};

class LatencyStats {
 public:
  // Keeps at most `capacity` samples per period (the newest); memory is fixed.
  explicit LatencyStats(size_t capacity = 4096) : samples_(capacity), scratch_(capacity) {}
  void Add(double seconds);
  // Summary of the samples since the last TakeSummary(), then starts a new period.
  LatencySummary TakeSummary();
  // Summary of every sample ever added (bounded to the newest `capacity`) without resetting.
  LatencySummary Peek() const;

 private:
  LatencySummary Summarize(size_t n) const;
  std::vector<double> samples_;
  mutable std::vector<double> scratch_;
  size_t next_ = 0;
  size_t count_ = 0;  // in the current period, capped at capacity
};

}  // namespace reflo::live

#endif  // REFLO_LIVE_LATENCY_STATS_H_
