#include "reflo/can/extension_frames.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include "reflo/core/pose2.h"

namespace reflo::can {
namespace {

void Note(const Quantized& q, bool* clamped) {
  if (clamped != nullptr && q.outcome != QuantizeOutcome::kInRange) *clamped = true;
}

int64_t Field(double value, double units_per_si, int64_t lo, int64_t hi, bool* clamped) {
  const Quantized q = Quantize(value, units_per_si, lo, hi);
  Note(q, clamped);
  return q.value;
}

// A standard deviation in field units; 0xFFFE when it does not fit.
uint16_t Sigma(double variance, double units_per_si, bool* clamped) {
  const Quantized q = Quantize(std::sqrt(variance), units_per_si, 0, kSigmaSaturated);
  Note(q, clamped);
  return static_cast<uint16_t>(q.value);
}

double SigmaValue(uint16_t raw, double resolution) {
  return raw >= kSigmaSaturated ? std::numeric_limits<double>::infinity() : raw * resolution;
}

}  // namespace

Status ExtensionFrameOptions::Validate() const {
  const struct {
    const char* name;
    const ExtensionFrameOption* option;
  } frames[] = {
      {"quality", &quality}, {"velocity", &velocity}, {"covariance", &covariance}, {"timestamp", &timestamp}};
  for (const auto& a : frames) {
    if (!a.option->enabled) continue;
    char id[16];
    std::snprintf(id, sizeof(id), "0x%X", a.option->id);
    if (a.option->id > kMaxStandardId) {
      return Status::InvalidInput(std::string("CAN ") + a.name + " frame ID " + id +
                                  " is not an 11-bit standard ID (0..0x7FF)");
    }
    if (IsSorlaReservedId(a.option->id)) {
      return Status::InvalidInput(std::string("CAN ") + a.name + " frame ID " + id +
                                  " is reserved by the SORLA protocol (0x244-0x24A, 0x25F, 0x260)");
    }
    for (const auto& b : frames) {
      if (&a != &b && b.option->enabled && b.option->id == a.option->id) {
        return Status::InvalidInput(std::string("CAN ") + a.name + " and " + b.name + " frames both use ID " +
                                    id);
      }
    }
  }
  return Status::Ok();
}

CanFrame EncodeQualityFrame(uint32_t id, const QualityFields& q, bool* clamped) {
  CanFrame f;
  f.id = id;
  f.dlc = 7;
  PutUint16Be(static_cast<uint16_t>(Field(q.rms, 1e4, 0, 0xFFFF, clamped)), &f.data[0]);
  f.data[2] = static_cast<uint8_t>(Field(q.matched, 1.0, 0, 255, clamped));
  f.data[3] = static_cast<uint8_t>(Field(q.detected, 1.0, 0, 255, clamped));
  f.data[4] = q.nav_status;
  f.data[5] = q.detail;
  // A code the decoders would refuse (status 1-3 carries none) goes out as 0, flagged.
  const uint8_t code = FailReasonCode(q.reason);
  const bool localized = q.nav_status >= 1 && q.nav_status <= 3;
  const bool sendable = code < kNumFailReasons && (code == 0 || !localized);
  if (!sendable && clamped != nullptr) *clamped = true;
  f.data[6] = sendable ? code : 0;
  return f;
}

CanFrame EncodeVelocityFrame(uint32_t id, const VelocityFields& v, bool* clamped) {
  CanFrame f;
  f.id = id;
  f.dlc = 6;
  constexpr int64_t kLo = std::numeric_limits<int16_t>::min(), kHi = std::numeric_limits<int16_t>::max();
  PutInt16Be(static_cast<int16_t>(Field(v.vx, 1e3, kLo, kHi, clamped)), &f.data[0]);
  PutInt16Be(static_cast<int16_t>(Field(v.vy, 1e3, kLo, kHi, clamped)), &f.data[2]);
  PutInt16Be(static_cast<int16_t>(Field(v.omega, 1e3, kLo, kHi, clamped)), &f.data[4]);
  return f;
}

CanFrame EncodeCovarianceFrame(uint32_t id, const Eigen::Matrix3d* covariance, bool* clamped) {
  CanFrame f;
  f.id = id;
  f.dlc = 8;
  const bool usable = covariance != nullptr && covariance->allFinite() && (*covariance)(0, 0) >= 0.0 &&
                      (*covariance)(1, 1) >= 0.0 && (*covariance)(2, 2) >= 0.0;
  if (!usable) {
    if (covariance != nullptr && clamped != nullptr) *clamped = true;  // given but unusable
    PutUint16Be(kSigmaNotAvailable, &f.data[0]);
    PutUint16Be(kSigmaNotAvailable, &f.data[2]);
    PutInt16Be(0, &f.data[4]);
    PutUint16Be(kSigmaNotAvailable, &f.data[6]);
    return f;
  }
  const Eigen::Matrix3d& c = *covariance;
  const double sxy = std::sqrt(c(0, 0) * c(1, 1));
  const double rho = sxy > 0.0 ? c(0, 1) / sxy : 0.0;
  PutUint16Be(Sigma(c(0, 0), 1e4, clamped), &f.data[0]);
  PutUint16Be(Sigma(c(1, 1), 1e4, clamped), &f.data[2]);
  PutInt16Be(static_cast<int16_t>(Field(rho, 1e4, -10000, 10000, clamped)), &f.data[4]);
  PutUint16Be(Sigma(c(2, 2), 1e3 * RadToDeg(1.0), clamped), &f.data[6]);
  return f;
}

CanFrame EncodeTimestampFrame(uint32_t id, double stamp, uint8_t counter, bool* clamped) {
  CanFrame f;
  f.id = id;
  f.dlc = 8;
  const SplitStamp t = SplitMicroseconds(stamp, int64_t{0xFFFFFFFF});
  if (clamped != nullptr && t.outcome != QuantizeOutcome::kInRange) *clamped = true;
  PutUint32Be(static_cast<uint32_t>(t.seconds), &f.data[0]);
  PutUint24Be(static_cast<uint32_t>(t.microseconds), &f.data[4]);
  f.data[7] = counter;
  return f;
}

FrameCheck DecodeQualityFrame(const CanFrame& frame, uint32_t id, QualityFields* out) {
  if (frame.id != id) return FrameCheck::kWrongId;
  // DLC 6: logs from before the reason byte.
  if (frame.dlc != 6 && frame.dlc != 7) return FrameCheck::kWrongDlc;
  const uint8_t status = frame.data[4];
  if (status > 5) return FrameCheck::kOutOfRange;
  const bool has_reason = frame.dlc == 7;
  const uint8_t code = has_reason ? frame.data[6] : 0;
  if (code >= kNumFailReasons) return FrameCheck::kOutOfRange;
  if (code != 0 && status >= 1 && status <= 3) return FrameCheck::kOutOfRange;  // localized: no reason
  out->rms = GetUint16Be(&frame.data[0]) * 1e-4;
  out->matched = frame.data[2];
  out->detected = frame.data[3];
  out->nav_status = status;
  out->detail = frame.data[5];
  out->reason = static_cast<FailReason>(code);
  out->has_reason = has_reason;
  return FrameCheck::kOk;
}

FrameCheck DecodeVelocityFrame(const CanFrame& frame, uint32_t id, VelocityFields* out) {
  if (frame.id != id) return FrameCheck::kWrongId;
  if (frame.dlc != 6) return FrameCheck::kWrongDlc;
  out->vx = GetInt16Be(&frame.data[0]) * 1e-3;
  out->vy = GetInt16Be(&frame.data[2]) * 1e-3;
  out->omega = GetInt16Be(&frame.data[4]) * 1e-3;
  return FrameCheck::kOk;
}

FrameCheck DecodeCovarianceFrame(const CanFrame& frame, uint32_t id, CovarianceFields* out) {
  if (frame.id != id) return FrameCheck::kWrongId;
  if (frame.dlc != 8) return FrameCheck::kWrongDlc;
  const uint16_t sx = GetUint16Be(&frame.data[0]), sy = GetUint16Be(&frame.data[2]);
  const int16_t rho = GetInt16Be(&frame.data[4]);
  const uint16_t st = GetUint16Be(&frame.data[6]);
  if (rho < -10000 || rho > 10000) return FrameCheck::kOutOfRange;
  out->available = sx != kSigmaNotAvailable && sy != kSigmaNotAvailable && st != kSigmaNotAvailable;
  out->sigma_x = SigmaValue(sx, 1e-4);
  out->sigma_y = SigmaValue(sy, 1e-4);
  out->rho_xy = rho * 1e-4;
  out->sigma_theta = SigmaValue(st, DegToRad(1e-3));
  return FrameCheck::kOk;
}

FrameCheck DecodeTimestampFrame(const CanFrame& frame, uint32_t id, TimestampFields* out) {
  if (frame.id != id) return FrameCheck::kWrongId;
  if (frame.dlc != 8) return FrameCheck::kWrongDlc;
  const uint32_t us = GetUint24Be(&frame.data[4]);
  if (us > 999999) return FrameCheck::kOutOfRange;
  out->stamp = GetUint32Be(&frame.data[0]) + us * 1e-6;
  out->counter = frame.data[7];
  return FrameCheck::kOk;
}

}  // namespace reflo::can
