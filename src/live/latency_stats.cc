#include "reflo/live/latency_stats.h"

#include <algorithm>

namespace reflo::live {

void LatencyStats::Add(double seconds) {
  if (samples_.empty()) return;
  samples_[next_] = seconds;
  next_ = (next_ + 1) % samples_.size();
  if (count_ < samples_.size()) ++count_;
}

LatencySummary LatencyStats::Summarize(size_t n) const {
  LatencySummary s;
  s.count = n;
  if (n == 0) return s;
  // The newest n samples end just before next_.
  for (size_t i = 0; i < n; ++i) scratch_[i] = samples_[(next_ + samples_.size() - n + i) % samples_.size()];
  auto begin = scratch_.begin(), end = scratch_.begin() + static_cast<std::ptrdiff_t>(n);
  std::nth_element(begin, begin + static_cast<std::ptrdiff_t>(n / 2), end);
  s.median_s = scratch_[n / 2];
  const size_t k99 = std::min(n - 1, (n * 99) / 100);
  std::nth_element(begin, begin + static_cast<std::ptrdiff_t>(k99), end);
  s.p99_s = scratch_[k99];
  s.max_s = *std::max_element(begin, end);
  return s;
}

LatencySummary LatencyStats::TakeSummary() {
  const LatencySummary s = Summarize(count_);
  count_ = 0;
  return s;
}

LatencySummary LatencyStats::Peek() const { return Summarize(count_); }

}  // namespace reflo::live
