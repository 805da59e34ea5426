// Frames reflo accepts from the vehicle controller (reflo's extension; SORLA
// itself never listens). Off by default; IDs configurable (defaults
// 0x258-0x25A, clear of SORLA's). Big-endian, described in calib/reflo.dbc.
//
//   set pose  DLC 8: x int24 mm | y int24 mm | theta int16 0.01 deg
//                    (-18000..18000)          -> Localizer::SetPose
//   command   DLC 1: 0x01 = re-initialize     -> Localizer::RequestReinitialization
//   odometry  DLC 8: v int32 um/s | omega int32 urad/s
//                                             -> Localizer::AddOdometry
//
// A frame with an unknown ID, a wrong DLC or a value out of range is ignored
// and counted; decoding never fails any other way.
#ifndef REFLO_CAN_INPUT_FRAMES_H_
#define REFLO_CAN_INPUT_FRAMES_H_

#include <cstdint>

#include "reflo/can/can_frame.h"
#include "reflo/common/status.h"
#include "reflo/core/pose2.h"
#include "reflo/core/types.h"

namespace reflo {
class Localizer;
}

namespace reflo::can {

struct InputFrameOptions {
  bool enabled = false;          // when false the live program does not read the bus
  uint32_t set_pose_id = 0x258;  // 11-bit ID of the set-pose frame
  uint32_t command_id = 0x259;   // 11-bit ID of the command frame
  uint32_t odometry_id = 0x25A;  // 11-bit ID of the wheel-odometry frame
  double max_speed = 10.0;       // m/s; |v| above is out of range (a forklift does < 3)
  double max_yaw_rate = 10.0;    // rad/s; |omega| above is out of range

  // IDs within 11 bits, distinct, not SORLA's; limits positive.
  Status Validate() const;
};

enum class InputKind : uint8_t { kSetPose, kReinitialize, kOdometry };

constexpr uint8_t kCommandReinitialize = 0x01;

struct InputCommand {
  InputKind kind = InputKind::kReinitialize;
  Pose2 T_map_vehicle;  // kSetPose
  OdomSample odometry;  // kOdometry (its stamp is the reception stamp)
  double stamp = 0.0;   // s, when the frame was received
};

struct InputCounters {
  uint64_t accepted = 0;
  uint64_t unknown_id = 0;
  uint64_t wrong_dlc = 0;
  uint64_t out_of_range = 0;
  uint64_t ignored() const { return unknown_id + wrong_dlc + out_of_range; }
};

class InputFrameDecoder {
 public:
  explicit InputFrameDecoder(const InputFrameOptions& options) : options_(options) {}

  // True and *out filled for a valid input frame; false (and counted) otherwise.
  bool Decode(const CanFrame& frame, double stamp, InputCommand* out);
  // Counts a frame the transport could not even represent (extended ID, RTR, error frame).
  void CountUnknown() { ++counters_.unknown_id; }

  const InputCounters& counters() const { return counters_; }

 private:
  const InputFrameOptions options_;
  InputCounters counters_;
};

// Hands a decoded command to the localizer.
void ApplyInputCommand(const InputCommand& command, Localizer* localizer);

// Encoders, for tests, tools and controllers that want reflo's layout.
CanFrame EncodeSetPoseFrame(uint32_t id, const Pose2& T_map_vehicle, bool* clamped);
CanFrame EncodeCommandFrame(uint32_t id, uint8_t command);
CanFrame EncodeOdometryFrame(uint32_t id, double v, double omega, bool* clamped);

}  // namespace reflo::can

#endif  // REFLO_CAN_INPUT_FRAMES_H_
