#include "reflo/can/sorla_frames.h"

#include <cmath>

namespace reflo::can {

bool IsSorlaReservedId(uint32_t id) { return (id >= 0x244 && id <= 0x24A) || id == 0x25F || id == 0x260; }

uint8_t SettingsByteForScanRate(double scan_rate_hz) {
  struct Code {
    double hz;
    uint8_t bits;
  };
  static constexpr Code kCodes[] = {{20.0, 0x01}, {30.0, 0x02}, {40.0, 0x04}, {50.0, 0x08}};
  for (const Code& c : kCodes) {
    // The R2000 runs at whole-Hz rates; half a hertz tells them apart.
    if (std::fabs(scan_rate_hz - c.hz) < 0.5) return c.bits;
  }
  return 0;
}

CanFrame EncodeStatusFrame(const SorlaStatus& status) {
  CanFrame f;
  f.id = kSorlaStatusId;
  f.dlc = 4;
  f.data[0] = status.output_mode;
  f.data[1] = status.device_id;
  f.data[2] = status.settings;
  f.data[3] = status.nav_status;
  return f;
}

CanFrame EncodePositionFrame(const SorlaPosition& position) {
  CanFrame f;
  f.id = kSorlaPositionId;
  f.dlc = 8;
  PutInt32Be(position.y_mm, &f.data[0]);  // Y first, as on the wire
  PutInt32Be(position.x_mm, &f.data[4]);
  return f;
}

CanFrame EncodeHeadingFrame(int32_t theta_cdeg, HeadingFormat format, uint32_t counter) {
  CanFrame f;
  f.id = kSorlaHeadingId;
  PutInt32Be(theta_cdeg, &f.data[0]);
  if (format == HeadingFormat::kEightBytesWithCounter) {
    f.dlc = 8;
    PutUint32Be(counter, &f.data[4]);
  } else {
    f.dlc = 4;
  }
  return f;
}

FrameCheck DecodeStatusFrame(const CanFrame& frame, SorlaStatus* out) {
  if (frame.id != kSorlaStatusId) return FrameCheck::kWrongId;
  if (frame.dlc != 4) return FrameCheck::kWrongDlc;
  if (frame.data[3] > 5) return FrameCheck::kOutOfRange;
  out->output_mode = frame.data[0];
  out->device_id = frame.data[1];
  out->settings = frame.data[2];
  out->nav_status = frame.data[3];
  return FrameCheck::kOk;
}

FrameCheck DecodePositionFrame(const CanFrame& frame, SorlaPosition* out) {
  if (frame.id != kSorlaPositionId) return FrameCheck::kWrongId;
  if (frame.dlc != 8) return FrameCheck::kWrongDlc;
  out->y_mm = GetInt32Be(&frame.data[0]);
  out->x_mm = GetInt32Be(&frame.data[4]);
  return FrameCheck::kOk;
}

FrameCheck DecodeHeadingFrame(const CanFrame& frame, SorlaHeading* out) {
  if (frame.id != kSorlaHeadingId) return FrameCheck::kWrongId;
  if (frame.dlc != 4 && frame.dlc != 8) return FrameCheck::kWrongDlc;
  const int32_t theta = GetInt32Be(&frame.data[0]);
  // SORLA documents -18000..18000; reflo itself never sends -18000.
  if (theta < -18000 || theta > 18000) return FrameCheck::kOutOfRange;
  out->theta_cdeg = theta;
  out->has_counter = frame.dlc == 8;
  out->counter = out->has_counter ? GetUint32Be(&frame.data[4]) : 0;
  return FrameCheck::kOk;
}

}  // namespace reflo::can
