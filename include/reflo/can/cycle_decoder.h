// Frames -> SORLA cycles, the inverse of cycle_encoder.h. A cycle is
// 0x260 status, 0x245 position, 0x244 heading, in that order, followed by
// any extension frames; it is complete when the next status frame (or the
// end of the input) arrives. Frames out of order, with a wrong DLC or an
// out-of-range value break the cycle they belong to: counted, never fatal.
#ifndef REFLO_CAN_CYCLE_DECODER_H_
#define REFLO_CAN_CYCLE_DECODER_H_

#include <cstdint>

#include "reflo/can/can_frame.h"
#include "reflo/can/extension_frames.h"
#include "reflo/can/sorla_frames.h"
#include "reflo/core/types.h"

namespace reflo::can {

struct DecodedCycle {
  double stamp = 0.0;  // s, of the cycle's status frame
  SorlaStatus status;
  SorlaPosition position;
  SorlaHeading heading;
  bool has_quality = false;
  QualityFields quality;
  bool has_velocity = false;
  VelocityFields velocity;
  bool has_covariance = false;
  CovarianceFields covariance;
  bool has_timestamp = false;
  TimestampFields timestamp;
};

struct DecoderCounters {
  uint64_t frames = 0;             // frames fed
  uint64_t cycles = 0;             // complete cycles emitted
  uint64_t incomplete_cycles = 0;  // started but never completed, or broken
  uint64_t out_of_order = 0;       // a SORLA frame where it cannot be
  uint64_t wrong_dlc = 0;
  uint64_t out_of_range = 0;
  uint64_t other_frames = 0;  // IDs that are neither SORLA's nor a known extension
};

class CycleDecoder {
 public:
  // extensions gives the IDs of the extension frames to recognise (enabled
  // or not: a log may carry them).
  explicit CycleDecoder(const ExtensionFrameOptions& extensions = ExtensionFrameOptions());

  // Feeds one frame; true when it finished the previous cycle, then in *out.
  bool Add(const CanFrame& frame, double stamp, DecodedCycle* out);
  // End of input: true when a complete cycle was pending.
  bool Finish(DecodedCycle* out);

  const DecoderCounters& counters() const { return counters_; }

 private:
  enum class Stage : uint8_t { kIdle, kStatus, kPosition, kComplete, kBroken };
  void Break(uint64_t* reason);
  void CountCheck(FrameCheck check);
  bool OutOfOrder(DecodedCycle* out);

  const ExtensionFrameOptions extensions_;
  Stage stage_ = Stage::kIdle;
  DecodedCycle pending_;
  DecoderCounters counters_;
};

// The pose CSV row of a decoded cycle: x, y in m, theta in rad (normalised),
// status from 0x260; rms, matched and (status 0/4/5) the reason from the
// quality frame when the log has one, else 0 / kNone.
PoseRecord ToPoseRecord(const DecodedCycle& cycle);

}  // namespace reflo::can

#endif  // REFLO_CAN_CYCLE_DECODER_H_
