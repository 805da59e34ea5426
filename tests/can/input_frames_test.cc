#include "reflo/can/input_frames.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "reflo/core/localizer.h"
#include "test_util.h"

namespace reflo::can {
namespace {

using testing::Frame;

class MockLocalizer : public Localizer {
 public:
  MOCK_METHOD(const LocalizationResult&, Process, (const Scan&), (override));
  MOCK_METHOD(void, AddOdometry, (const OdomSample&), (override));
  MOCK_METHOD(void, SetPose, (const Pose2&, double), (override));
  MOCK_METHOD(void, RequestReinitialization, (), (override));
};

InputFrameOptions Enabled() {
  InputFrameOptions o;
  o.enabled = true;
  return o;
}

TEST(InputFramesTest, SetPoseRoundTrip) {
  InputFrameDecoder decoder(Enabled());
  bool clamped = false;
  const CanFrame f = EncodeSetPoseFrame(0x258, Pose2(12.345, -6.789, DegToRad(-123.45)), &clamped);
  EXPECT_FALSE(clamped);
  // x = 12345 = 0x003039, y = -6789 = 0xFFE57B, theta = -12345 = 0xCFC7.
  EXPECT_EQ(f, Frame(0x258, {0x00, 0x30, 0x39, 0xFF, 0xE5, 0x7B, 0xCF, 0xC7}));
  InputCommand c;
  ASSERT_TRUE(decoder.Decode(f, 5.0, &c));
  EXPECT_EQ(c.kind, InputKind::kSetPose);
  EXPECT_DOUBLE_EQ(c.T_map_vehicle.x, 12.345);
  EXPECT_DOUBLE_EQ(c.T_map_vehicle.y, -6.789);
  EXPECT_NEAR(RadToDeg(c.T_map_vehicle.theta), -123.45, 1e-9);
  EXPECT_DOUBLE_EQ(c.stamp, 5.0);
  // Beyond int24 (8388.607 m) is clamped.
  EncodeSetPoseFrame(0x258, Pose2(9000.0, 0, 0), &clamped);
  EXPECT_TRUE(clamped);
}

TEST(InputFramesTest, CommandAndOdometry) {
  InputFrameDecoder decoder(Enabled());
  InputCommand c;
  ASSERT_TRUE(decoder.Decode(EncodeCommandFrame(0x259, kCommandReinitialize), 1.0, &c));
  EXPECT_EQ(c.kind, InputKind::kReinitialize);
  bool clamped = false;
  const CanFrame odo = EncodeOdometryFrame(0x25A, 1.2034, -0.0512, &clamped);
  EXPECT_EQ(odo, Frame(0x25A, {0x00, 0x12, 0x5C, 0xC8, 0xFF, 0xFF, 0x38, 0x00}));
  ASSERT_TRUE(decoder.Decode(odo, 2.5, &c));
  EXPECT_EQ(c.kind, InputKind::kOdometry);
  EXPECT_NEAR(c.odometry.v, 1.2034, 1e-12);
  EXPECT_NEAR(c.odometry.omega, -0.0512, 1e-12);
  EXPECT_DOUBLE_EQ(c.odometry.stamp, 2.5);
  EXPECT_EQ(decoder.counters().accepted, 2u);
}

TEST(InputFramesTest, BadFramesAreIgnoredAndCounted) {
  InputFrameDecoder decoder(Enabled());
  InputCommand c;
  c.kind = InputKind::kOdometry;
  bool clamped = false;
  const CanFrame bad[] = {
      Frame(0x258, {0, 0, 0, 0, 0, 0, 0}),               // wrong DLC
      Frame(0x258, {0, 0, 0, 0, 0, 0, 0x46, 0x51}),      // theta 180.01 deg
      Frame(0x258, {0, 0, 0, 0, 0, 0, 0xB9, 0xAF}),      // theta -180.01 deg
      Frame(0x259, {}),                                  // wrong DLC
      Frame(0x259, {1, 0}),                              // wrong DLC
      Frame(0x259, {2}),                                 // unknown command
      Frame(0x25A, {0, 0, 0, 0}),                        // wrong DLC
      EncodeOdometryFrame(0x25A, 10.5, 0.0, &clamped),   // faster than max_speed
      EncodeOdometryFrame(0x25A, 0.0, -10.5, &clamped),  // yaw rate too high
      Frame(0x260, {1, 5, 1, 2}),                        // not an input frame
      Frame(0x7FF, {}),
  };
  for (const CanFrame& f : bad) EXPECT_FALSE(decoder.Decode(f, 0.0, &c)) << f.id;
  EXPECT_EQ(decoder.counters().accepted, 0u);
  EXPECT_EQ(decoder.counters().wrong_dlc, 4u);
  EXPECT_EQ(decoder.counters().out_of_range, 5u);
  EXPECT_EQ(decoder.counters().unknown_id, 2u);
  EXPECT_EQ(decoder.counters().ignored(), 11u);
  EXPECT_EQ(c.kind, InputKind::kOdometry);  // untouched
}

TEST(InputFramesTest, ConfigurableIdsAndValidation) {
  InputFrameOptions o = Enabled();
  o.set_pose_id = 0x300;
  ASSERT_TRUE(o.Validate().ok());
  InputFrameDecoder decoder(o);
  InputCommand c;
  bool clamped;
  EXPECT_TRUE(decoder.Decode(EncodeSetPoseFrame(0x300, Pose2(1, 2, 0), &clamped), 0.0, &c));
  EXPECT_FALSE(decoder.Decode(EncodeSetPoseFrame(0x258, Pose2(1, 2, 0), &clamped), 0.0, &c));

  o.command_id = 0x300;
  EXPECT_NE(o.Validate().message().find("both use ID 0x300"), std::string::npos);
  o = Enabled();
  o.odometry_id = 0x244;
  EXPECT_NE(o.Validate().message().find("SORLA"), std::string::npos);
  o = Enabled();
  o.odometry_id = 0x1000;
  EXPECT_FALSE(o.Validate().ok());
  o = Enabled();
  o.max_speed = 0.0;
  EXPECT_FALSE(o.Validate().ok());
}

TEST(InputFramesTest, CommandsReachTheLocalizer) {
  ::testing::StrictMock<MockLocalizer> localizer;
  InputCommand set;
  set.kind = InputKind::kSetPose;
  set.T_map_vehicle = Pose2(1.0, 2.0, 0.5);
  set.stamp = 7.0;
  EXPECT_CALL(localizer, SetPose(::testing::_, 7.0)).WillOnce([](const Pose2& p, double) {
    EXPECT_DOUBLE_EQ(p.x, 1.0);
    EXPECT_DOUBLE_EQ(p.theta, 0.5);
  });
  ApplyInputCommand(set, &localizer);

  InputCommand reinit;
  reinit.kind = InputKind::kReinitialize;
  EXPECT_CALL(localizer, RequestReinitialization());
  ApplyInputCommand(reinit, &localizer);

  InputCommand odo;
  odo.kind = InputKind::kOdometry;
  odo.odometry.v = 0.7;
  EXPECT_CALL(localizer, AddOdometry(::testing::Field(&OdomSample::v, 0.7)));
  ApplyInputCommand(odo, &localizer);
}

}  // namespace
}  // namespace reflo::can
