// Hands the input frames waiting on the bus (set pose, re-initialize, wheel
// odometry; input_frames.h) to the Localizer. `reflo run` calls it on its
// localize thread, before each scan is processed and at idle wake-ups.
//
// Stamps: every frame of one poll gets the stamp the caller gives, on the
// scanner clock (the localizer's time base); the raw socket read gives no
// per-frame time. In `reflo run` that is the end time of the scan about to be
// processed (the idle wake-up time while no scans come), so the resolution is
// the poll period: one scan period while scans come (50 ms at 20 Hz), the
// pipeline's idle period (silence_scans scan periods, 100 ms by default)
// while none do. Within a poll the frames keep their arrival order.
//
// Before the scanner clock is known (no scan yet) odometry has no time base
// and is discarded (counted); the newest set-pose or re-initialize request is
// held and applied, stamped with the clock, at the first poll that has one
// (just before the first scan is processed). Only the newest such request
// matters: each one replaces the localizer's state.
#ifndef REFLO_CAN_INPUT_APPLIER_H_
#define REFLO_CAN_INPUT_APPLIER_H_

#include <cstdint>
#include <vector>

#include "reflo/can/input_frames.h"

namespace reflo {
class Localizer;
}

namespace reflo::can {

class CanOutput;

// What PollAndApply did, per kind (one call, or summed in totals()).
struct InputApplyCounts {
  uint64_t set_pose = 0;           // Localizer::SetPose calls
  uint64_t reinitialize = 0;       // Localizer::RequestReinitialization calls
  uint64_t odometry = 0;           // Localizer::AddOdometry calls
  uint64_t held = 0;               // set-pose / re-initialize requests held for want of a clock
  uint64_t superseded = 0;         // held requests replaced by a newer one before they were applied
  uint64_t odometry_no_clock = 0;  // odometry samples discarded: no scanner clock yet

  uint64_t applied() const { return set_pose + reinitialize + odometry; }
  void Add(const InputApplyCounts& o);
};

class InputApplier {
 public:
  // Reserves the command buffer: PollAndApply does not allocate.
  InputApplier();

  // Non-blocking: decodes what CanOutput::PollInput returns (at most
  // CanOutput::kMaxInputFramesPerPoll frames, so a flood drains over several
  // calls) and applies it in arrival order. stamp: s, scanner clock, the
  // reception time of what is read; NaN (or infinite) while it is not known. Nothing is read when the
  // output has input frames disabled. Not thread-safe: the caller serializes
  // it with CanOutput::Publish (they share the socket).
  InputApplyCounts PollAndApply(CanOutput* output, double stamp, Localizer* localizer);

  const InputApplyCounts& totals() const { return totals_; }
  // A set-pose / re-initialize request waits for the scanner clock.
  bool has_held() const { return has_held_; }

 private:
  void Apply(InputCommand command, double stamp, Localizer* localizer, InputApplyCounts* counts);

  std::vector<InputCommand> commands_;
  InputCommand held_;
  bool has_held_ = false;
  InputApplyCounts totals_;
};

}  // namespace reflo::can

#endif  // REFLO_CAN_INPUT_APPLIER_H_
