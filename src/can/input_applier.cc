#include "reflo/can/input_applier.h"

#include <cmath>

#include "reflo/can/can_output.h"
#include "reflo/core/localizer.h"

namespace reflo::can {

void InputApplyCounts::Add(const InputApplyCounts& o) {
  set_pose += o.set_pose;
  reinitialize += o.reinitialize;
  odometry += o.odometry;
  held += o.held;
  superseded += o.superseded;
  odometry_no_clock += o.odometry_no_clock;
}

InputApplier::InputApplier() { commands_.reserve(CanOutput::kMaxInputFramesPerPoll); }

void InputApplier::Apply(InputCommand command, double stamp, Localizer* localizer, InputApplyCounts* counts) {
  // One stamp per poll: the caller's reception time (see the header for its resolution).
  command.stamp = stamp;
  command.odometry.stamp = stamp;
  ApplyInputCommand(command, localizer);
  switch (command.kind) {
    case InputKind::kSetPose:
      ++counts->set_pose;
      break;
    case InputKind::kReinitialize:
      ++counts->reinitialize;
      break;
    case InputKind::kOdometry:
      ++counts->odometry;
      break;
  }
}

InputApplyCounts InputApplier::PollAndApply(CanOutput* output, double stamp, Localizer* localizer) {
  InputApplyCounts counts;
  const bool have_clock = std::isfinite(stamp);
  if (have_clock && has_held_) {
    has_held_ = false;
    Apply(held_, stamp, localizer, &counts);
  }
  output->PollInput(stamp, &commands_);
  for (const InputCommand& c : commands_) {
    if (have_clock) {
      Apply(c, stamp, localizer, &counts);
    } else if (c.kind == InputKind::kOdometry) {
      ++counts.odometry_no_clock;
    } else {
      if (has_held_) ++counts.superseded;
      held_ = c;
      has_held_ = true;
      ++counts.held;
    }
  }
  totals_.Add(counts);
  return counts;
}

}  // namespace reflo::can
