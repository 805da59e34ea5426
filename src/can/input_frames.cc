#include "reflo/can/input_frames.h"

#include <cmath>
#include <cstdio>
#include <string>

#include "reflo/can/quantize.h"
#include "reflo/can/sorla_frames.h"
#include "reflo/core/localizer.h"

namespace reflo::can {
namespace {

int64_t Field(double value, double units_per_si, int64_t lo, int64_t hi, bool* clamped) {
  const Quantized q = Quantize(value, units_per_si, lo, hi);
  if (clamped != nullptr && q.outcome != QuantizeOutcome::kInRange) *clamped = true;
  return q.value;
}

constexpr int64_t kInt24Min = -(1 << 23), kInt24Max = (1 << 23) - 1;
constexpr int64_t kInt32Min = INT32_MIN, kInt32Max = INT32_MAX;

}  // namespace

Status InputFrameOptions::Validate() const {
  const struct {
    const char* name;
    uint32_t id;
  } ids[] = {{"set-pose", set_pose_id}, {"command", command_id}, {"odometry", odometry_id}};
  for (const auto& a : ids) {
    char hex[16];
    std::snprintf(hex, sizeof(hex), "0x%X", a.id);
    if (a.id > kMaxStandardId) {
      return Status::InvalidInput(std::string("CAN ") + a.name + " input frame ID " + hex +
                                  " is not an 11-bit standard ID (0..0x7FF)");
    }
    if (IsSorlaReservedId(a.id)) {
      return Status::InvalidInput(std::string("CAN ") + a.name + " input frame ID " + hex +
                                  " is reserved by the SORLA protocol (0x244-0x24A, 0x25F, 0x260)");
    }
    for (const auto& b : ids) {
      if (&a != &b && a.id == b.id) {
        return Status::InvalidInput(std::string("CAN ") + a.name + " and " + b.name +
                                    " input frames both use ID " + hex);
      }
    }
  }
  if (!(max_speed > 0.0) || !(max_yaw_rate > 0.0)) {
    return Status::InvalidInput("CAN input limits max_speed and max_yaw_rate must be positive");
  }
  return Status::Ok();
}

bool InputFrameDecoder::Decode(const CanFrame& frame, double stamp, InputCommand* out) {
  if (frame.id == options_.set_pose_id) {
    if (frame.dlc != 8) return ++counters_.wrong_dlc, false;
    const int16_t theta_cdeg = GetInt16Be(&frame.data[6]);
    if (theta_cdeg < -18000 || theta_cdeg > 18000) return ++counters_.out_of_range, false;
    out->kind = InputKind::kSetPose;
    out->T_map_vehicle = Pose2(GetInt24Be(&frame.data[0]) * 1e-3, GetInt24Be(&frame.data[3]) * 1e-3,
                               DegToRad(theta_cdeg * 0.01));
  } else if (frame.id == options_.command_id) {
    if (frame.dlc != 1) return ++counters_.wrong_dlc, false;
    if (frame.data[0] != kCommandReinitialize) return ++counters_.out_of_range, false;
    out->kind = InputKind::kReinitialize;
  } else if (frame.id == options_.odometry_id) {
    if (frame.dlc != 8) return ++counters_.wrong_dlc, false;
    const double v = GetInt32Be(&frame.data[0]) * 1e-6;
    const double omega = GetInt32Be(&frame.data[4]) * 1e-6;
    if (std::fabs(v) > options_.max_speed || std::fabs(omega) > options_.max_yaw_rate) {
      return ++counters_.out_of_range, false;
    }
    out->kind = InputKind::kOdometry;
    out->odometry.stamp = stamp;
    out->odometry.v = v;
    out->odometry.omega = omega;
  } else {
    return ++counters_.unknown_id, false;
  }
  out->stamp = stamp;
  ++counters_.accepted;
  return true;
}

void ApplyInputCommand(const InputCommand& command, Localizer* localizer) {
  switch (command.kind) {
    case InputKind::kSetPose:
      localizer->SetPose(command.T_map_vehicle, command.stamp);
      break;
    case InputKind::kReinitialize:
      localizer->RequestReinitialization();
      break;
    case InputKind::kOdometry:
      localizer->AddOdometry(command.odometry);
      break;
  }
}

CanFrame EncodeSetPoseFrame(uint32_t id, const Pose2& T_map_vehicle, bool* clamped) {
  CanFrame f;
  f.id = id;
  f.dlc = 8;
  PutInt24Be(static_cast<int32_t>(Field(T_map_vehicle.x, 1e3, kInt24Min, kInt24Max, clamped)), &f.data[0]);
  PutInt24Be(static_cast<int32_t>(Field(T_map_vehicle.y, 1e3, kInt24Min, kInt24Max, clamped)), &f.data[3]);
  const Quantized theta = HeadingToCentiDegrees(T_map_vehicle.theta);
  if (clamped != nullptr && theta.outcome != QuantizeOutcome::kInRange) *clamped = true;
  PutInt16Be(static_cast<int16_t>(theta.value), &f.data[6]);
  return f;
}

CanFrame EncodeCommandFrame(uint32_t id, uint8_t command) {
  CanFrame f;
  f.id = id;
  f.dlc = 1;
  f.data[0] = command;
  return f;
}

CanFrame EncodeOdometryFrame(uint32_t id, double v, double omega, bool* clamped) {
  CanFrame f;
  f.id = id;
  f.dlc = 8;
  PutInt32Be(static_cast<int32_t>(Field(v, 1e6, kInt32Min, kInt32Max, clamped)), &f.data[0]);
  PutInt32Be(static_cast<int32_t>(Field(omega, 1e6, kInt32Min, kInt32Max, clamped)), &f.data[4]);
  return f;
}

}  // namespace reflo::can
