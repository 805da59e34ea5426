// The three SORLA V6 frames, byte for byte as observed on the wire
// (shared/reference/sorla-can-protocol.md, interfaces.md section 7):
//
//   0x260 status   DLC 4: output-mode bits, device ID, settings, nav status
//   0x245 position DLC 8: Y int32 BE mm (bytes 0-3), X int32 BE mm (bytes 4-7)
//   0x244 heading  DLC 4: theta int32 BE, 0.01 deg, CCW, (-18000, 18000]
//                  DLC 8: ... then a uint32 BE frame counter (bytes 4-7)
//
// Sent once per scan in that order. These functions only pack and unpack;
// the per-scan policy (status 0/4/5, counters) is in cycle_encoder.h.
#ifndef REFLO_CAN_SORLA_FRAMES_H_
#define REFLO_CAN_SORLA_FRAMES_H_

#include <cstdint>

#include "reflo/can/can_frame.h"

namespace reflo::can {

constexpr uint32_t kSorlaStatusId = 0x260;
constexpr uint32_t kSorlaPositionId = 0x245;
constexpr uint32_t kSorlaHeadingId = 0x244;
// Every ID the SORLA V6 document reserves (0x244-0x24A, 0x25F, 0x260):
// extension frames must not use them.
bool IsSorlaReservedId(uint32_t id);

// Heading frame layout.
enum class HeadingFormat : uint8_t {
  kFourBytes = 0,              // V6 / CAN_data.txt
  kEightBytesWithCounter = 1,  // 2020 test-report build: + uint32 BE counter
};

// Output-mode bit 0: pose frames on (SORLA's only observed value is 1).
constexpr uint8_t kOutputModePose = 0x01;

// Settings byte, low nibble one-hot scan rate: 20 Hz 0x01, 30 Hz 0x02,
// 40 Hz 0x04, 50 Hz 0x08. Returns 0 for a rate without a code (the
// high nibble, a sample-count code in the PDF, is 0 in every SORLA log).
uint8_t SettingsByteForScanRate(double scan_rate_hz);

struct SorlaStatus {
  uint8_t output_mode = kOutputModePose;  // bitmask, 1 = pose frames
  uint8_t device_id = 5;                  // 1..255
  uint8_t settings = 0x01;                // 20 Hz
  uint8_t nav_status = 0;                 // 0..5 (NavStatus)
};

struct SorlaPosition {
  int32_t x_mm = 0;
  int32_t y_mm = 0;
};

struct SorlaHeading {
  int32_t theta_cdeg = 0;  // 0.01 deg
  bool has_counter = false;
  uint32_t counter = 0;
};

CanFrame EncodeStatusFrame(const SorlaStatus& status);
CanFrame EncodePositionFrame(const SorlaPosition& position);
CanFrame EncodeHeadingFrame(int32_t theta_cdeg, HeadingFormat format, uint32_t counter);

// Result of unpacking one received frame. Anything but kOk leaves the output
// untouched; callers count the reason and go on.
enum class FrameCheck : uint8_t {
  kOk = 0,
  kWrongId,     // not the frame this decoder is for
  kWrongDlc,    // length differs from the layout
  kOutOfRange,  // e.g. status > 5, |heading| > 18000
};

FrameCheck DecodeStatusFrame(const CanFrame& frame, SorlaStatus* out);
FrameCheck DecodePositionFrame(const CanFrame& frame, SorlaPosition* out);
FrameCheck DecodeHeadingFrame(const CanFrame& frame, SorlaHeading* out);

}  // namespace reflo::can

#endif  // REFLO_CAN_SORLA_FRAMES_H_
