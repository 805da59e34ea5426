#include "reflo/can/cycle_encoder.h"

#include <gtest/gtest.h>

#include <cmath>

#include "reflo/can/cycle_decoder.h"
#include "reflo/core/fail_reason.h"
#include "reflo/core/pose2.h"
#include "test_util.h"

namespace reflo::can {
namespace {

using testing::Frame;

LocalizationResult Result(NavStatus status, double x, double y, double theta, double stamp = 1.0) {
  LocalizationResult r;
  r.stamp = stamp;
  r.status = status;
  r.T_map_vehicle = Pose2(x, y, theta);
  return r;
}

TEST(CycleEncoderTest, OrderAndBytesOfOneScan) {
  CycleEncoder encoder{SorlaFrameOptions(), ExtensionFrameOptions()};
  CycleFrames f;
  ASSERT_EQ(encoder.Encode(Result(NavStatus::kGood, 5.2754, -0.1166, DegToRad(-3.02)), &f), 3);
  EXPECT_EQ(f[0], Frame(0x260, {1, 5, 1, 2}));
  EXPECT_EQ(f[1], Frame(0x245, {255, 255, 255, 139, 0, 0, 20, 155}));
  EXPECT_EQ(f[2], Frame(0x244, {255, 255, 254, 210}));
}

TEST(CycleEncoderTest, NotLocalizedSendsZeroPose) {
  CycleEncoder encoder{SorlaFrameOptions(), ExtensionFrameOptions()};
  CycleFrames f;
  // Whatever pose the localizer carries before its first fix, zeros go out (report Fig. 6).
  ASSERT_EQ(encoder.Encode(Result(NavStatus::kNotLocalized, 12.0, -3.0, 1.0), &f), 3);
  EXPECT_EQ(f[0], Frame(0x260, {1, 5, 1, 0}));
  EXPECT_EQ(f[1], Frame(0x245, {0, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(f[2], Frame(0x244, {0, 0, 0, 0}));
  // Also after a good pose: status 0 means no pose.
  encoder.Encode(Result(NavStatus::kGood, 1.0, 1.0, 0.5), &f);
  encoder.Encode(Result(NavStatus::kNotLocalized, 1.0, 1.0, 0.5), &f);
  EXPECT_EQ(f[1], Frame(0x245, {0, 0, 0, 0, 0, 0, 0, 0}));
}

TEST(CycleEncoderTest, MismatchSendsPredictionByDefault) {
  CycleEncoder encoder{SorlaFrameOptions(), ExtensionFrameOptions()};
  CycleFrames f;
  encoder.Encode(Result(NavStatus::kGood, 1.0, 2.0, 0.0), &f);
  for (NavStatus s : {NavStatus::kMismatch, NavStatus::kFailure}) {
    encoder.Encode(Result(s, 1.1, 2.2, DegToRad(10.0)), &f);
    EXPECT_EQ(f[0].data[3], static_cast<uint8_t>(s));
    SorlaPosition p;
    ASSERT_EQ(DecodePositionFrame(f[1], &p), FrameCheck::kOk);
    EXPECT_EQ(p.x_mm, 1100);
    EXPECT_EQ(p.y_mm, 2200);
    SorlaHeading h;
    ASSERT_EQ(DecodeHeadingFrame(f[2], &h), FrameCheck::kOk);
    EXPECT_EQ(h.theta_cdeg, 1000);
  }
}

TEST(CycleEncoderTest, HoldPolicyRepeatsLastGoodPose) {
  SorlaFrameOptions options;
  options.unmatched_pose = UnmatchedPosePolicy::kHoldLastGood;
  CycleEncoder encoder{options, ExtensionFrameOptions()};
  CycleFrames f;
  // Nothing good yet: zeros even for status 4.
  encoder.Encode(Result(NavStatus::kMismatch, 7.0, 7.0, 1.0), &f);
  EXPECT_EQ(f[1], Frame(0x245, {0, 0, 0, 0, 0, 0, 0, 0}));
  encoder.Encode(Result(NavStatus::kExcellent, 1.089, 0.564, DegToRad(178.57)), &f);
  const CanFrame position = f[1], heading = f[2];
  encoder.Encode(Result(NavStatus::kMismatch, 1.5, 0.9, 0.2), &f);
  EXPECT_EQ(f[1], position);
  EXPECT_EQ(f[2], heading);
  encoder.Encode(Result(NavStatus::kFailure, 9.5, 0.9, 0.2), &f);
  EXPECT_EQ(f[1], position);
  EXPECT_EQ(f[0].data[3], 5);
}

TEST(CycleEncoderTest, NonFinitePoseIsNeverSent) {
  CycleEncoder encoder{SorlaFrameOptions(), ExtensionFrameOptions()};
  CycleFrames f;
  encoder.Encode(Result(NavStatus::kGood, 1.0, 2.0, 0.3), &f);
  const CanFrame position = f[1];
  LocalizationResult bad = Result(NavStatus::kMismatch, 0, 0, 0);
  bad.T_map_vehicle.x = std::nan("");
  encoder.Encode(bad, &f);
  EXPECT_EQ(f[1], position);
  EXPECT_EQ(encoder.counters().non_finite_poses, 1u);
  EXPECT_EQ(encoder.counters().clamped_cycles, 1u);
}

TEST(CycleEncoderTest, ClampsBeyondInt32) {
  CycleEncoder encoder{SorlaFrameOptions(), ExtensionFrameOptions()};
  CycleFrames f;
  encoder.Encode(Result(NavStatus::kGood, 5.0e6, -5.0e6, 0.0), &f);
  EXPECT_EQ(f[1], Frame(0x245, {0x80, 0, 0, 0, 0x7F, 0xFF, 0xFF, 0xFF}));
  EXPECT_EQ(encoder.counters().clamped_cycles, 1u);
}

TEST(CycleEncoderTest, HeadingWrapAtMinus180) {
  CycleEncoder encoder{SorlaFrameOptions(), ExtensionFrameOptions()};
  CycleFrames f;
  encoder.Encode(Result(NavStatus::kGood, 0, 0, DegToRad(-179.999)), &f);
  EXPECT_EQ(f[2], Frame(0x244, {0, 0, 0x46, 0x50}));  // +18000
}

TEST(CycleEncoderTest, ConfigurableStatusBytesAndCounter) {
  SorlaFrameOptions options;
  options.device_id = 17;
  options.output_mode = 0x11;
  options.scan_rate_hz = 50.0;
  options.heading_format = HeadingFormat::kEightBytesWithCounter;
  ASSERT_TRUE(options.Validate().ok());
  CycleEncoder encoder{options, ExtensionFrameOptions()};
  CycleFrames f;
  for (uint32_t k = 0; k < 3; ++k) {
    encoder.Encode(Result(NavStatus::kNormal, 0, 0, DegToRad(-1.6)), &f);
    EXPECT_EQ(f[0], Frame(0x260, {0x11, 17, 0x08, 3}));
    EXPECT_EQ(f[2], Frame(0x244, {0xFF, 0xFF, 0xFF, 0x60, 0, 0, 0, static_cast<int>(k)}));
  }
  options.settings_byte = 0x51;
  CycleEncoder explicit_settings{options, ExtensionFrameOptions()};
  explicit_settings.Encode(Result(NavStatus::kNormal, 0, 0, 0), &f);
  EXPECT_EQ(f[0].data[2], 0x51);
}

TEST(CycleEncoderTest, OptionsValidate) {
  SorlaFrameOptions o;
  EXPECT_TRUE(o.Validate().ok());
  o.device_id = 0;
  EXPECT_NE(o.Validate().message().find("device_id"), std::string::npos);
  o.device_id = 256;
  EXPECT_FALSE(o.Validate().ok());
  o = SorlaFrameOptions();
  o.settings_byte = 300;
  EXPECT_FALSE(o.Validate().ok());
  o = SorlaFrameOptions();
  o.output_mode = -1;
  EXPECT_FALSE(o.Validate().ok());
  o = SorlaFrameOptions();
  o.scan_rate_hz = 0.0;
  EXPECT_FALSE(o.Validate().ok());
}

TEST(CycleEncoderTest, ExtensionFramesRoundTrip) {
  ExtensionFrameOptions ext;
  ext.quality.enabled = ext.velocity.enabled = ext.covariance.enabled = ext.timestamp.enabled = true;
  ASSERT_TRUE(ext.Validate().ok());
  CycleEncoder encoder{SorlaFrameOptions(), ext};
  LocalizationResult r = Result(NavStatus::kExcellent, 3.0, 4.0, 0.5, 1700000000.049965);
  r.rms = 0.00412;
  r.matched = 7;
  r.detected = 9;
  r.velocity = Eigen::Vector3d(1.2345, -0.0204, 0.0512);
  r.has_covariance = true;
  r.covariance << 4e-6, 1e-6, 0, 1e-6, 9e-6, 0, 0, 0, 1e-6;
  CycleFrames f;
  ASSERT_EQ(encoder.Encode(r, &f), 7);
  EXPECT_EQ(f[3].id, 0x250u);
  EXPECT_EQ(f[4].id, 0x251u);
  EXPECT_EQ(f[5].id, 0x252u);
  EXPECT_EQ(f[6].id, 0x253u);

  CycleDecoder decoder(ext);
  DecodedCycle c;
  for (int i = 0; i < 7; ++i) ASSERT_FALSE(decoder.Add(f[i], r.stamp, &c));
  ASSERT_TRUE(decoder.Finish(&c));
  ASSERT_TRUE(c.has_quality && c.has_velocity && c.has_covariance && c.has_timestamp);
  EXPECT_NEAR(c.quality.rms, 0.0041, 1e-12);  // 0.1 mm resolution
  EXPECT_EQ(c.quality.matched, 7);
  EXPECT_EQ(c.quality.detected, 9);
  EXPECT_EQ(c.quality.nav_status, 1);
  EXPECT_EQ(c.quality.detail, kDetailCovarianceValid);
  EXPECT_NEAR(c.velocity.vx, 1.235, 1e-12);  // 1 mm/s
  EXPECT_NEAR(c.velocity.vy, -0.020, 1e-12);
  EXPECT_NEAR(c.velocity.omega, 0.051, 1e-12);  // 1 mrad/s
  EXPECT_TRUE(c.covariance.available);
  EXPECT_NEAR(c.covariance.sigma_x, 0.002, 1e-12);
  EXPECT_NEAR(c.covariance.sigma_y, 0.003, 1e-12);
  EXPECT_NEAR(c.covariance.rho_xy, 1.0 / 6.0, 1e-4);
  EXPECT_NEAR(c.covariance.sigma_theta, 1e-3, DegToRad(1e-3) / 2);
  EXPECT_NEAR(c.timestamp.stamp, 1700000000.049965, 1e-6);
  EXPECT_EQ(c.timestamp.counter, 0);
}

TEST(CycleEncoderTest, QualityDetailFlags) {
  ExtensionFrameOptions ext;
  ext.quality.enabled = ext.covariance.enabled = true;
  CycleEncoder encoder{SorlaFrameOptions(), ext};
  CycleFrames f;
  encoder.Encode(Result(NavStatus::kMismatch, 1, 1, 0), &f);
  EXPECT_EQ(f[3].data[5], kDetailPosePredicted);
  EXPECT_EQ(f[4], Frame(0x252, {0xFF, 0xFF, 0xFF, 0xFF, 0, 0, 0xFF, 0xFF}));  // no covariance
  LocalizationResult r = Result(NavStatus::kGood, 1, 1, 0);
  r.rms = 7.0;  // 7 m: beyond 6553.5 mm
  encoder.Encode(r, &f);
  EXPECT_EQ(f[3].data[5], kDetailValueClamped);
  EXPECT_EQ(f[3].data[0], 0xFF);
  EXPECT_EQ(f[3].data[1], 0xFF);

  SorlaFrameOptions hold;
  hold.unmatched_pose = UnmatchedPosePolicy::kHoldLastGood;
  CycleEncoder holder{hold, ext};
  holder.Encode(Result(NavStatus::kFailure, 1, 1, 0), &f);
  EXPECT_EQ(f[3].data[5], kDetailPoseHeld);
}

TEST(ExtensionFrameOptionsTest, Validate) {
  ExtensionFrameOptions ext;
  EXPECT_TRUE(ext.Validate().ok());
  ext.quality.enabled = true;
  ext.quality.id = 0x245;
  EXPECT_NE(ext.Validate().message().find("reserved by the SORLA protocol"), std::string::npos);
  ext.quality.id = 0x800;
  EXPECT_NE(ext.Validate().message().find("11-bit"), std::string::npos);
  ext.quality.id = 0x300;
  ext.velocity.enabled = true;
  ext.velocity.id = 0x300;
  EXPECT_NE(ext.Validate().message().find("both use ID 0x300"), std::string::npos);
  ext.velocity.enabled = false;  // a disabled frame's ID does not matter
  EXPECT_TRUE(ext.Validate().ok());
}

TEST(ExtensionFramesTest, BadFramesRejected) {
  QualityFields q;
  VelocityFields v;
  CovarianceFields c;
  TimestampFields t;
  EXPECT_EQ(DecodeQualityFrame(Frame(0x250, {0, 0, 0, 0, 0}), 0x250, &q), FrameCheck::kWrongDlc);
  EXPECT_EQ(DecodeQualityFrame(Frame(0x250, {0, 0, 0, 0, 4, 0, 3, 0}), 0x250, &q), FrameCheck::kWrongDlc);
  EXPECT_EQ(DecodeQualityFrame(Frame(0x250, {0, 0, 0, 0, 9, 0}), 0x250, &q), FrameCheck::kOutOfRange);
  // Reason byte: beyond the last code, and a reason on a localized (status 1-3) frame.
  EXPECT_EQ(DecodeQualityFrame(Frame(0x250, {0, 0, 0, 0, 4, 0, kNumFailReasons}), 0x250, &q),
            FrameCheck::kOutOfRange);
  EXPECT_EQ(DecodeQualityFrame(Frame(0x250, {0, 0, 0, 0, 0, 0, 255}), 0x250, &q), FrameCheck::kOutOfRange);
  EXPECT_EQ(DecodeQualityFrame(Frame(0x250, {0, 0, 0, 0, 2, 0, 3}), 0x250, &q), FrameCheck::kOutOfRange);
  EXPECT_EQ(DecodeQualityFrame(Frame(0x251, {0, 0, 0, 0, 0, 0}), 0x250, &q), FrameCheck::kWrongId);
  EXPECT_EQ(DecodeVelocityFrame(Frame(0x251, {0, 0}), 0x251, &v), FrameCheck::kWrongDlc);
  EXPECT_EQ(DecodeCovarianceFrame(Frame(0x252, {0, 0, 0, 0, 0x7F, 0, 0, 0}), 0x252, &c),
            FrameCheck::kOutOfRange);  // rho > 1
  EXPECT_EQ(DecodeTimestampFrame(Frame(0x253, {0, 0, 0, 0, 0xFF, 0xFF, 0xFF, 0}), 0x253, &t),
            FrameCheck::kOutOfRange);  // microseconds > 999999
}

TEST(ExtensionFramesTest, QualityFrameCarriesEveryReasonInByte6) {
  for (FailReason reason : kAllFailReasons) {
    for (uint8_t status : {0, 4, 5}) {
      QualityFields q;
      q.rms = 0.0123;
      q.matched = 2;
      q.detected = 5;
      q.nav_status = status;
      q.detail = kDetailPosePredicted;
      q.reason = reason;
      bool clamped = false;
      const CanFrame f = EncodeQualityFrame(0x250, q, &clamped);
      EXPECT_FALSE(clamped) << ToString(reason);
      ASSERT_EQ(f.dlc, 7);
      EXPECT_EQ(f.data[6], static_cast<int>(reason));
      QualityFields back;
      ASSERT_EQ(DecodeQualityFrame(f, 0x250, &back), FrameCheck::kOk) << ToString(reason);
      EXPECT_EQ(back.reason, reason);
      EXPECT_TRUE(back.has_reason);
      EXPECT_EQ(back.nav_status, status);
      EXPECT_EQ(back.detail, kDetailPosePredicted);
      EXPECT_EQ(back.matched, 2);
      EXPECT_NEAR(back.rms, 0.0123, 1e-12);
    }
  }
}

TEST(ExtensionFramesTest, QualityFrameOfDlc6StillDecodesWithoutReason) {
  // The frame before the reason byte: rms 4.1 mm, 7 matched, 9 detected, status 4, pose predicted.
  QualityFields q;
  q.reason = FailReason::kJump;  // stale value from an earlier frame: overwritten
  q.has_reason = true;
  ASSERT_EQ(DecodeQualityFrame(Frame(0x250, {0x00, 0x29, 7, 9, 4, 1}), 0x250, &q), FrameCheck::kOk);
  EXPECT_NEAR(q.rms, 0.0041, 1e-12);
  EXPECT_EQ(q.matched, 7);
  EXPECT_EQ(q.detected, 9);
  EXPECT_EQ(q.nav_status, 4);
  EXPECT_EQ(q.detail, kDetailPosePredicted);
  EXPECT_EQ(q.reason, FailReason::kNone);
  EXPECT_FALSE(q.has_reason);
}

TEST(ExtensionFramesTest, QualityEncoderNeverSendsAReasonItsDecoderRefuses) {
  QualityFields q;
  q.nav_status = 2;  // localized: no reason on the wire
  q.reason = FailReason::kRms;
  bool clamped = false;
  CanFrame f = EncodeQualityFrame(0x250, q, &clamped);
  EXPECT_EQ(f.data[6], 0);
  EXPECT_TRUE(clamped);
  q.nav_status = 4;
  q.reason = static_cast<FailReason>(kNumFailReasons);  // not a code
  clamped = false;
  f = EncodeQualityFrame(0x250, q, &clamped);
  EXPECT_EQ(f.data[6], 0);
  EXPECT_TRUE(clamped);
  QualityFields back;
  EXPECT_EQ(DecodeQualityFrame(f, 0x250, &back), FrameCheck::kOk);
}

TEST(CycleEncoderTest, ReasonGoesFromTheResultToThePoseRecord) {
  ExtensionFrameOptions ext;
  ext.quality.enabled = true;
  CycleEncoder encoder{SorlaFrameOptions(), ext};
  CycleDecoder decoder(ext);
  DecodedCycle c;
  CycleFrames f;
  LocalizationResult r = Result(NavStatus::kMismatch, 1, 2, 0.1);
  r.reason = FailReason::kWeakGeometry;
  ASSERT_EQ(encoder.Encode(r, &f), 4);
  EXPECT_EQ(f[3].dlc, 7);
  EXPECT_EQ(f[3].data[6], FailReasonCode(FailReason::kWeakGeometry));
  EXPECT_EQ(f[3].data[5] & kDetailValueClamped, 0);
  for (int i = 0; i < 4; ++i) ASSERT_FALSE(decoder.Add(f[i], 1.0, &c));
  ASSERT_TRUE(decoder.Finish(&c));
  ASSERT_TRUE(c.has_quality);
  EXPECT_TRUE(c.quality.has_reason);
  EXPECT_EQ(ToPoseRecord(c).reason, FailReason::kWeakGeometry);
  // A localized result's stale reason is not sent, and the cycle says a value was clamped.
  r = Result(NavStatus::kExcellent, 1, 2, 0.1);
  r.reason = FailReason::kJump;
  ASSERT_EQ(encoder.Encode(r, &f), 4);
  EXPECT_EQ(f[3].data[6], 0);
  EXPECT_NE(f[3].data[5] & kDetailValueClamped, 0);
}

TEST(CycleDecoderTest, BadReasonCodeIsCountedAndKeepsThePose) {
  ExtensionFrameOptions ext;
  CycleDecoder decoder(ext);
  DecodedCycle c;
  ASSERT_FALSE(decoder.Add(Frame(0x260, {1, 5, 1, 4}), 1.0, &c));
  ASSERT_FALSE(decoder.Add(Frame(0x245, {0, 0, 0, 1, 0, 0, 0, 2}), 1.0, &c));
  ASSERT_FALSE(decoder.Add(Frame(0x244, {0, 0, 0, 3}), 1.0, &c));
  ASSERT_FALSE(decoder.Add(Frame(0x250, {0, 0x29, 7, 9, 4, 1, 200}), 1.0, &c));
  ASSERT_TRUE(decoder.Finish(&c));
  EXPECT_EQ(decoder.counters().out_of_range, 1u);
  EXPECT_FALSE(c.has_quality);
  EXPECT_EQ(c.position.x_mm, 2);
  const PoseRecord r = ToPoseRecord(c);
  EXPECT_EQ(r.status, NavStatus::kMismatch);
  EXPECT_EQ(r.reason, FailReason::kNone);
  EXPECT_EQ(r.matched, 0);
}

TEST(ExtensionFramesTest, TimestampCarriesMicroseconds) {
  bool clamped = false;
  const CanFrame f = EncodeTimestampFrame(0x253, 12.9999996, 200, &clamped);
  TimestampFields t;
  ASSERT_EQ(DecodeTimestampFrame(f, 0x253, &t), FrameCheck::kOk);
  EXPECT_DOUBLE_EQ(t.stamp, 13.0);
  EXPECT_EQ(t.counter, 200);
  EXPECT_FALSE(clamped);
  EncodeTimestampFrame(0x253, -1.0, 0, &clamped);
  EXPECT_TRUE(clamped);
}

}  // namespace
}  // namespace reflo::can
