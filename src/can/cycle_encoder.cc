#include "reflo/can/cycle_encoder.h"

#include <cstdint>
#include <string>

#include "reflo/can/quantize.h"

namespace reflo::can {

Status SorlaFrameOptions::Validate() const {
  if (output_mode < 0 || output_mode > 255) {
    return Status::InvalidInput("CAN output_mode must be 0..255 (a bitmask; SORLA sends 1), got " +
                                std::to_string(output_mode));
  }
  if (device_id < 1 || device_id > 255) {
    return Status::InvalidInput("CAN device_id must be 1..255, got " + std::to_string(device_id));
  }
  if (settings_byte < -1 || settings_byte > 255) {
    return Status::InvalidInput("CAN settings_byte must be -1 (from the scan rate) or 0..255, got " +
                                std::to_string(settings_byte));
  }
  if (!(scan_rate_hz > 0.0)) {
    return Status::InvalidInput("CAN scan_rate_hz must be positive, got " + std::to_string(scan_rate_hz));
  }
  return Status::Ok();
}

uint8_t SorlaFrameOptions::Settings() const {
  return settings_byte >= 0 ? static_cast<uint8_t>(settings_byte) : SettingsByteForScanRate(scan_rate_hz);
}

CycleEncoder::CycleEncoder(const SorlaFrameOptions& sorla, const ExtensionFrameOptions& extensions)
    : sorla_(sorla), extensions_(extensions), settings_(sorla.Settings()) {}

int CycleEncoder::Encode(const LocalizationResult& result, CycleFrames* frames) {
  const NavStatus status = result.status;
  const bool unmatched = status == NavStatus::kMismatch || status == NavStatus::kFailure;
  bool clamped = false;
  uint8_t detail = 0;

  // Which pose goes on the wire.
  Pose2 pose;  // zeros: status 0, or nothing good yet
  bool have_pose = false;
  if (IsLocalized(status) || (unmatched && sorla_.unmatched_pose == UnmatchedPosePolicy::kSendPrediction)) {
    if (result.T_map_vehicle.allFinite()) {
      pose = result.T_map_vehicle;
      have_pose = true;
      if (IsLocalized(status)) {
        last_good_ = pose;
        has_last_good_ = true;
      }
    } else {
      ++counters_.non_finite_poses;
      clamped = true;
    }
  }
  if (!have_pose && status != NavStatus::kNotLocalized && has_last_good_) pose = last_good_;
  if (unmatched) {
    detail |= (have_pose ? kDetailPosePredicted : kDetailPoseHeld);
  }

  SorlaStatus s;
  s.output_mode = static_cast<uint8_t>(sorla_.output_mode);
  s.device_id = static_cast<uint8_t>(sorla_.device_id);
  s.settings = settings_;
  s.nav_status = static_cast<uint8_t>(status);

  const Quantized x = Quantize(pose.x, 1e3, INT32_MIN, INT32_MAX);
  const Quantized y = Quantize(pose.y, 1e3, INT32_MIN, INT32_MAX);
  const Quantized theta = HeadingToCentiDegrees(pose.theta);
  clamped = clamped || x.outcome != QuantizeOutcome::kInRange || y.outcome != QuantizeOutcome::kInRange ||
            theta.outcome != QuantizeOutcome::kInRange;
  SorlaPosition p;
  p.x_mm = static_cast<int32_t>(x.value);
  p.y_mm = static_cast<int32_t>(y.value);

  CycleFrames& f = *frames;
  int n = 0;
  f[n++] = EncodeStatusFrame(s);
  f[n++] = EncodePositionFrame(p);
  f[n++] = EncodeHeadingFrame(static_cast<int32_t>(theta.value), sorla_.heading_format, counter_);

  // The quality frame's detail byte reports clamping in the frames after it,
  // so it is filled in last.
  int quality_index = -1;
  if (extensions_.quality.enabled) quality_index = n++;
  if (extensions_.velocity.enabled) {
    VelocityFields v;
    v.vx = result.velocity.x();
    v.vy = result.velocity.y();
    v.omega = result.velocity.z();
    f[n++] = EncodeVelocityFrame(extensions_.velocity.id, v, &clamped);
  }
  if (result.has_covariance) detail |= kDetailCovarianceValid;
  if (extensions_.covariance.enabled) {
    f[n++] = EncodeCovarianceFrame(extensions_.covariance.id,
                                   result.has_covariance ? &result.covariance : nullptr, &clamped);
  }
  if (extensions_.timestamp.enabled) {
    f[n++] = EncodeTimestampFrame(extensions_.timestamp.id, result.stamp, static_cast<uint8_t>(counter_),
                                  &clamped);
  }
  if (quality_index >= 0) {
    QualityFields q;
    q.rms = result.rms;
    q.matched = result.matched;
    q.detected = result.detected;
    q.nav_status = s.nav_status;
    q.reason = result.reason;
    bool quality_clamped = false;
    CanFrame frame = EncodeQualityFrame(extensions_.quality.id, q, &quality_clamped);
    clamped = clamped || quality_clamped;
    frame.data[5] = static_cast<uint8_t>(detail | (clamped ? kDetailValueClamped : 0));
    f[quality_index] = frame;
  }

  ++counters_.cycles;
  if (clamped) ++counters_.clamped_cycles;
  ++counter_;  // uint32: wraps at 2^32 by definition
  return n;
}

}  // namespace reflo::can
