// A scan source played again and again, for runs longer than the source: the
// fake scanner's --loop (the live soak drives a 153 s lap for days). At the
// end of the source it is opened afresh and its stamps are shifted by the
// span of one pass plus one scan period, so that they run on monotonically
// and the step across the wrap is an ordinary one.
#ifndef REFLO_LIVE_LOOP_SOURCE_H_
#define REFLO_LIVE_LOOP_SOURCE_H_

#include <atomic>
#include <cstdint>
#include <functional>

#include "reflo/common/status.h"
#include "reflo/live/fake_r2000.h"

namespace reflo::live {

// Opens the source from its first scan (a log from its start, a simulator
// from the start of its trajectory).
using ScanSourceOpener = std::function<StatusOr<ScanSource>()>;

class LoopingSource {
 public:
  explicit LoopingSource(ScanSourceOpener open) : open_(std::move(open)) {}

  // The next scan; the error of a failed (re)open or read; EndOfData only
  // for a source without scans (nothing to loop).
  Status Next(Scan* scan);
  // Passes completed (wraps so far); readable from any thread.
  uint64_t laps() const { return laps_.load(); }

 private:
  ScanSourceOpener open_;
  ScanSource source_;
  bool opened_ = false;
  uint64_t scans_this_pass_ = 0;
  double first_stamp_ = 0;    // s, of this pass, before the shift
  double last_stamp_ = 0;     // s, of this pass, before the shift
  double last_duration_s_ = 0;  // s, first to last beam of the last scan
  double min_step_s_ = 0;     // s, smallest positive stamp step of the first pass (one scan period)
  double offset_s_ = 0;       // s, added to the source's stamps
  std::atomic<uint64_t> laps_{0};
};

}  // namespace reflo::live

#endif  // REFLO_LIVE_LOOP_SOURCE_H_
