#include "reflo/can/cycle_decoder.h"

#include "reflo/core/pose2.h"

namespace reflo::can {

CycleDecoder::CycleDecoder(const ExtensionFrameOptions& extensions) : extensions_(extensions) {}

void CycleDecoder::Break(uint64_t* reason) {
  if (reason != nullptr) ++*reason;
  if (stage_ != Stage::kIdle && stage_ != Stage::kBroken) ++counters_.incomplete_cycles;
  stage_ = Stage::kBroken;
}

bool CycleDecoder::OutOfOrder(DecodedCycle* out) {
  // A stray frame after a complete cycle does not spoil that cycle.
  const bool emitted = stage_ == Stage::kComplete;
  if (emitted) {
    *out = pending_;
    ++counters_.cycles;
    stage_ = Stage::kIdle;
  }
  // Frames after an already broken cycle are not counted again.
  if (stage_ != Stage::kBroken) Break(&counters_.out_of_order);
  return emitted;
}

void CycleDecoder::CountCheck(FrameCheck check) {
  Break(check == FrameCheck::kWrongDlc ? &counters_.wrong_dlc : &counters_.out_of_range);
}

bool CycleDecoder::Add(const CanFrame& frame, double stamp, DecodedCycle* out) {
  ++counters_.frames;
  bool emitted = false;
  FrameCheck check = FrameCheck::kOk;
  switch (frame.id) {
    case kSorlaStatusId: {
      SorlaStatus status;
      check = DecodeStatusFrame(frame, &status);
      if (stage_ == Stage::kComplete) {
        *out = pending_;
        ++counters_.cycles;
        emitted = true;
      } else if (stage_ == Stage::kStatus || stage_ == Stage::kPosition) {
        ++counters_.incomplete_cycles;
      }
      if (check != FrameCheck::kOk) {
        stage_ = Stage::kIdle;  // the finished cycle was counted above
        CountCheck(check);
        return emitted;
      }
      pending_ = DecodedCycle();
      pending_.stamp = stamp;
      pending_.status = status;
      stage_ = Stage::kStatus;
      return emitted;
    }
    case kSorlaPositionId:
      if (stage_ != Stage::kStatus) return OutOfOrder(out);
      check = DecodePositionFrame(frame, &pending_.position);
      if (check != FrameCheck::kOk) return CountCheck(check), false;
      stage_ = Stage::kPosition;
      return false;
    case kSorlaHeadingId:
      if (stage_ != Stage::kPosition) return OutOfOrder(out);
      check = DecodeHeadingFrame(frame, &pending_.heading);
      if (check != FrameCheck::kOk) return CountCheck(check), false;
      stage_ = Stage::kComplete;
      return false;
    default:
      break;
  }
  // Extension frames belong to the complete cycle before them.
  const bool complete = stage_ == Stage::kComplete;
  if (frame.id == extensions_.quality.id) {
    check = DecodeQualityFrame(frame, frame.id, &pending_.quality);
    pending_.has_quality = complete && check == FrameCheck::kOk;
  } else if (frame.id == extensions_.velocity.id) {
    check = DecodeVelocityFrame(frame, frame.id, &pending_.velocity);
    pending_.has_velocity = complete && check == FrameCheck::kOk;
  } else if (frame.id == extensions_.covariance.id) {
    check = DecodeCovarianceFrame(frame, frame.id, &pending_.covariance);
    pending_.has_covariance = complete && check == FrameCheck::kOk;
  } else if (frame.id == extensions_.timestamp.id) {
    check = DecodeTimestampFrame(frame, frame.id, &pending_.timestamp);
    pending_.has_timestamp = complete && check == FrameCheck::kOk;
  } else {
    ++counters_.other_frames;
    return false;
  }
  // A bad extension frame is counted but does not spoil the SORLA pose.
  if (check == FrameCheck::kWrongDlc) ++counters_.wrong_dlc;
  if (check == FrameCheck::kOutOfRange) ++counters_.out_of_range;
  return false;
}

bool CycleDecoder::Finish(DecodedCycle* out) {
  const Stage stage = stage_;
  stage_ = Stage::kIdle;
  if (stage == Stage::kComplete) {
    *out = pending_;
    ++counters_.cycles;
    return true;
  }
  if (stage == Stage::kStatus || stage == Stage::kPosition) ++counters_.incomplete_cycles;
  return false;
}

PoseRecord ToPoseRecord(const DecodedCycle& cycle) {
  PoseRecord r;
  r.stamp = cycle.stamp;
  r.T_map_vehicle = Pose2(cycle.position.x_mm * 1e-3, cycle.position.y_mm * 1e-3,
                          DegToRad(cycle.heading.theta_cdeg * 0.01));
  r.status = static_cast<NavStatus>(cycle.status.nav_status);
  if (cycle.has_quality) {
    r.rms = cycle.quality.rms;
    r.matched = cycle.quality.matched;
    // The quality frame's status can disagree with 0x260's in a damaged log; a
    // localized row never carries a reason (the pose CSV refuses one).
    if (!IsLocalized(r.status)) r.reason = cycle.quality.reason;
  }
  return r;
}

}  // namespace reflo::can
