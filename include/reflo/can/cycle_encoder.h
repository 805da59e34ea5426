// One LocalizationResult -> the frames of one scan, in send order:
// 0x260 status, 0x245 position, 0x244 heading, then the enabled extension
// frames (quality, velocity, covariance, timestamp).
//
// Pose fields by navigation status (sorla-can-protocol.md section 7):
//   0 (not localized)  all pose bytes zero, as SORLA does before its first fix;
//   1-3                the localizer's pose, remembered as the last good one;
//   4/5 (mismatch, failure) the localizer's pose, i.e. its motion prediction
//                      (kSendPrediction, default), or the last good pose
//                      unchanged as SORLA was observed to do (kHoldLastGood;
//                      zeros when there never was one).
// A pose that is not finite is never sent: the last good pose (or zeros)
// goes out instead and the cycle is counted.
//
// Quantization: quantize.h (round half away from zero, clamp to int32;
// heading normalised to (-18000, 18000] 0.01 deg).
#ifndef REFLO_CAN_CYCLE_ENCODER_H_
#define REFLO_CAN_CYCLE_ENCODER_H_

#include <array>
#include <cstdint>

#include "reflo/can/can_frame.h"
#include "reflo/can/extension_frames.h"
#include "reflo/can/sorla_frames.h"
#include "reflo/common/status.h"
#include "reflo/core/localizer.h"

namespace reflo::can {

enum class UnmatchedPosePolicy : uint8_t {
  kSendPrediction = 0,  // status 4/5: send the localizer's prediction (reflo default)
  kHoldLastGood = 1,    // status 4/5: repeat the last status 1-3 pose (SORLA's wire behaviour)
};

struct SorlaFrameOptions {
  int output_mode = kOutputModePose;  // byte 0 of 0x260, 0..255 (bit0 = pose frames; SORLA sends 1)
  int device_id = 5;                  // byte 1 of 0x260, 1..255
  double scan_rate_hz = 20.0;         // Hz; gives the settings byte when settings_byte < 0
  int settings_byte = -1;             // byte 2 of 0x260: -1 = from scan_rate_hz (20 Hz -> 0x01), else 0..255
  HeadingFormat heading_format = HeadingFormat::kFourBytes;  // 4-byte V6 or 8-byte with counter
  UnmatchedPosePolicy unmatched_pose = UnmatchedPosePolicy::kSendPrediction;  // status 4/5 pose

  Status Validate() const;
  // The settings byte actually sent.
  uint8_t Settings() const;
};

constexpr int kMaxFramesPerCycle = 7;
using CycleFrames = std::array<CanFrame, kMaxFramesPerCycle>;

struct EncoderCounters {
  uint64_t cycles = 0;
  uint64_t clamped_cycles = 0;    // some field clamped (e.g. |x| > 2147 km) or not finite
  uint64_t non_finite_poses = 0;  // pose replaced by the last good one / zeros
};

class CycleEncoder {
 public:
  // Options must have passed Validate().
  CycleEncoder(const SorlaFrameOptions& sorla, const ExtensionFrameOptions& extensions);

  // Fills frames[0..n) for one scan and returns n. No allocation.
  int Encode(const LocalizationResult& result, CycleFrames* frames);

  const EncoderCounters& counters() const { return counters_; }
  // The value of the next frame counter (8-byte heading, timestamp frame).
  uint32_t next_counter() const { return counter_; }

 private:
  const SorlaFrameOptions sorla_;
  const ExtensionFrameOptions extensions_;
  const uint8_t settings_;
  bool has_last_good_ = false;
  Pose2 last_good_;
  uint32_t counter_ = 0;
  EncoderCounters counters_;
};

}  // namespace reflo::can

#endif  // REFLO_CAN_CYCLE_ENCODER_H_
