#include "reflo/live/loop_source.h"

#include <string>

namespace reflo::live {

Status LoopingSource::Next(Scan* scan) {
  for (int attempt = 0; attempt < 2; ++attempt) {
    if (!opened_) {
      StatusOr<ScanSource> s = open_();
      if (!s.ok()) return s.status();
      source_ = std::move(*s);
      opened_ = true;
      scans_this_pass_ = 0;
    }
    const Status s = source_(scan);
    if (s.ok()) {
      if (scans_this_pass_ == 0) {
        first_stamp_ = scan->stamp;
      } else if (laps_.load() == 0) {
        // The period from the first pass's smallest step: a dropped scan
        // (a gap of two periods) does not stretch it.
        const double step = scan->stamp - last_stamp_;
        if (step > 0 && (min_step_s_ == 0 || step < min_step_s_)) min_step_s_ = step;
      }
      last_stamp_ = scan->stamp;
      last_duration_s_ = scan->EndTime() - scan->stamp;
      ++scans_this_pass_;
      scan->stamp += offset_s_;
      return Status::Ok();
    }
    if (s.code() != StatusCode::kEndOfData) return s;
    if (scans_this_pass_ == 0) return s;  // an empty source (or pass): nothing to play again
    // A one-scan source has no step: one scan's duration stands for the period.
    double period = min_step_s_;
    if (period <= 0) period = last_duration_s_;
    if (!(period > 0)) {
      return Status::InvalidInput("loop: the source's stamps do not advance (no scan period to loop with)");
    }
    offset_s_ += last_stamp_ - first_stamp_ + period;
    laps_.fetch_add(1);
    opened_ = false;
  }
  return Status::Internal("loop: unreachable");
}

}  // namespace reflo::live
