// reflo's own frames beyond SORLA's three, all off by default, each with a
// configurable 11-bit ID (defaults 0x250-0x253, clear of SORLA's
// 0x244-0x24A/0x25F/0x260). Big-endian like SORLA's; calib/reflo.dbc
// describes every signal.
//
//   quality    DLC 7: rms uint16 0.1 mm | matched u8 | detected u8 |
//                     nav status u8 | detail flags u8 (StatusDetail bits) |
//                     reason u8 (FailReasonCode, fail_reason.h; 0 on status 1-3).
//                     Decoders also take the older DLC 6 frame, without the reason.
//   velocity   DLC 6: vx int16 mm/s | vy int16 mm/s | omega int16 mrad/s
//                     (vehicle frame)
//   covariance DLC 8: sigma_x u16 0.1 mm | sigma_y u16 0.1 mm |
//                     rho_xy int16 1e-4 | sigma_theta u16 0.001 deg;
//                     0xFFFF = not available, 0xFFFE = saturated
//   timestamp  DLC 8: stamp seconds u32 | microseconds u24 | counter u8
//                     (the pose's stamp; counter +1 per scan, wraps at 256)
#ifndef REFLO_CAN_EXTENSION_FRAMES_H_
#define REFLO_CAN_EXTENSION_FRAMES_H_

#include <Eigen/Core>
#include <cstdint>

#include "reflo/can/can_frame.h"
#include "reflo/can/quantize.h"
#include "reflo/can/sorla_frames.h"
#include "reflo/common/status.h"
#include "reflo/core/fail_reason.h"

namespace reflo::can {

struct ExtensionFrameOption {
  bool enabled = false;  // sent once per scan after SORLA's three when true
  uint32_t id = 0;       // 11-bit ID
};

struct ExtensionFrameOptions {
  ExtensionFrameOption quality{false, 0x250};
  ExtensionFrameOption velocity{false, 0x251};
  ExtensionFrameOption covariance{false, 0x252};
  ExtensionFrameOption timestamp{false, 0x253};

  // IDs within 11 bits, distinct, not SORLA's.
  Status Validate() const;
};

// Bits of the quality frame's detail byte.
enum StatusDetail : uint8_t {
  kDetailPosePredicted = 0x01,    // status 4/5: pose is the localizer's prediction
  kDetailPoseHeld = 0x02,         // status 4/5: pose is the last good one, held
  kDetailCovarianceValid = 0x04,  // the covariance frame carries a real value
  kDetailValueClamped = 0x08,     // some field of this cycle was clamped or not finite
};

constexpr uint16_t kSigmaNotAvailable = 0xFFFF;
constexpr uint16_t kSigmaSaturated = 0xFFFE;

struct QualityFields {
  double rms = 0.0;  // m
  int matched = 0;
  int detected = 0;
  uint8_t nav_status = 0;
  uint8_t detail = 0;  // StatusDetail bits
  // Why the scan is not localized (status 0/4/5). The encoder sends kNone on
  // status 1-3, and kNone with kDetailValueClamped for a value outside FailReason.
  FailReason reason = FailReason::kNone;
  // Decoding: true when the frame carried the reason byte (DLC 7). A DLC 6
  // frame, from before it, leaves reason kNone: unknown, not "localized".
  bool has_reason = false;
};

struct VelocityFields {
  double vx = 0.0;     // m/s, vehicle frame
  double vy = 0.0;     // m/s
  double omega = 0.0;  // rad/s
};

struct CovarianceFields {
  bool available = false;
  double sigma_x = 0.0;      // m
  double sigma_y = 0.0;      // m
  double rho_xy = 0.0;       // correlation of x and y, -1..1
  double sigma_theta = 0.0;  // rad
};

struct TimestampFields {
  double stamp = 0.0;  // s
  uint8_t counter = 0;
};

// Encoders; *clamped (may be null) is set when some field was clamped or not finite.
CanFrame EncodeQualityFrame(uint32_t id, const QualityFields& q, bool* clamped);
CanFrame EncodeVelocityFrame(uint32_t id, const VelocityFields& v, bool* clamped);
CanFrame EncodeCovarianceFrame(uint32_t id, const Eigen::Matrix3d* covariance, bool* clamped);
CanFrame EncodeTimestampFrame(uint32_t id, double stamp, uint8_t counter, bool* clamped);

// Decoders (id is the configured one); like sorla_frames.h they never throw.
FrameCheck DecodeQualityFrame(const CanFrame& frame, uint32_t id, QualityFields* out);
FrameCheck DecodeVelocityFrame(const CanFrame& frame, uint32_t id, VelocityFields* out);
FrameCheck DecodeCovarianceFrame(const CanFrame& frame, uint32_t id, CovarianceFields* out);
FrameCheck DecodeTimestampFrame(const CanFrame& frame, uint32_t id, TimestampFields* out);

}  // namespace reflo::can

#endif  // REFLO_CAN_EXTENSION_FRAMES_H_
