// InputApplier: input frames written as `struct can_frame` bytes to the peer
// of a socketpair standing in for the CAN socket, polled through CanOutput
// and applied to a recording localizer.
#include "reflo/can/input_applier.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <linux/can.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include "reflo/can/can_output.h"
#include "reflo/can/socketcan_sink.h"
#include "reflo/core/localizer.h"
#include "socketpair_bus.h"

namespace reflo::can {
namespace {

// Records every call, in order.
class RecordingLocalizer : public Localizer {
 public:
  struct Call {
    InputKind kind;
    Pose2 pose;
    double stamp = 0;
    double v = 0, omega = 0;
  };
  const LocalizationResult& Process(const Scan&) override { return result_; }
  void AddOdometry(const OdomSample& s) override {
    calls.push_back({InputKind::kOdometry, Pose2(), s.stamp, s.v, s.omega});
  }
  void SetPose(const Pose2& T, double stamp) override { calls.push_back({InputKind::kSetPose, T, stamp}); }
  void RequestReinitialization() override { calls.push_back({InputKind::kReinitialize, Pose2(), 0}); }
  std::vector<Call> calls;

 private:
  LocalizationResult result_;
};

// Frames go in through a socketpair standing in for the CAN socket.
class InputApplierTest : public ::testing::Test {
 protected:
  // 4 MB buffers: room for the flood test's frames (each message costs far more than 16 bytes).
  void Open(bool input_enabled) { ASSERT_TRUE(bus_.Open(input_enabled, 4 << 20)); }
  bool WriteRaw(canid_t can_id, const uint8_t* data, int dlc) { return bus_.WriteRaw(can_id, data, dlc); }
  bool Write(const CanFrame& f) { return bus_.Write(f); }

  testing::SocketpairBus bus_;
  RecordingLocalizer localizer_;
  InputApplier applier_;
};

TEST_F(InputApplierTest, EachKindReachesTheLocalizerInArrivalOrderWithTheGivenStamp) {
  Open(true);
  bool clamped = false;
  ASSERT_TRUE(Write(EncodeCommandFrame(0x259, kCommandReinitialize)));
  ASSERT_TRUE(Write(EncodeSetPoseFrame(0x258, Pose2(12.345, -6.789, DegToRad(-123.45)), &clamped)));
  ASSERT_TRUE(Write(EncodeOdometryFrame(0x25A, 0.5, 0.1, &clamped)));
  ASSERT_TRUE(Write(EncodeOdometryFrame(0x25A, -0.25, -0.02, &clamped)));
  ASSERT_FALSE(clamped);

  const InputApplyCounts n = applier_.PollAndApply(bus_.output(), 1234.5, &localizer_);
  EXPECT_EQ(n.reinitialize, 1u);
  EXPECT_EQ(n.set_pose, 1u);
  EXPECT_EQ(n.odometry, 2u);
  EXPECT_EQ(n.applied(), 4u);
  EXPECT_EQ(n.held + n.superseded + n.odometry_no_clock, 0u);
  ASSERT_EQ(localizer_.calls.size(), 4u);
  EXPECT_EQ(localizer_.calls[0].kind, InputKind::kReinitialize);
  EXPECT_EQ(localizer_.calls[1].kind, InputKind::kSetPose);
  // The frame's resolution: 1 mm, 0.01 deg.
  EXPECT_NEAR(localizer_.calls[1].pose.x, 12.345, 1e-9);
  EXPECT_NEAR(localizer_.calls[1].pose.y, -6.789, 1e-9);
  EXPECT_NEAR(RadToDeg(localizer_.calls[1].pose.theta), -123.45, 1e-9);
  EXPECT_DOUBLE_EQ(localizer_.calls[1].stamp, 1234.5);
  EXPECT_EQ(localizer_.calls[2].kind, InputKind::kOdometry);
  EXPECT_DOUBLE_EQ(localizer_.calls[2].stamp, 1234.5);
  EXPECT_NEAR(localizer_.calls[2].v, 0.5, 1e-6);  // 1 um/s
  EXPECT_NEAR(localizer_.calls[2].omega, 0.1, 1e-6);
  EXPECT_NEAR(localizer_.calls[3].v, -0.25, 1e-6);
  EXPECT_DOUBLE_EQ(localizer_.calls[3].stamp, 1234.5);
  EXPECT_EQ(bus_.output()->input_counters().accepted, 4u);

  // Nothing waiting: nothing applied, totals kept.
  EXPECT_EQ(applier_.PollAndApply(bus_.output(), 1234.6, &localizer_).applied(), 0u);
  EXPECT_EQ(localizer_.calls.size(), 4u);
  EXPECT_EQ(applier_.totals().applied(), 4u);
  EXPECT_EQ(applier_.totals().odometry, 2u);
}

TEST_F(InputApplierTest, BadFramesAreIgnoredAndCounted) {
  Open(true);
  const uint8_t eight[8] = {0, 0, 1, 0, 0, 2, 0, 3};
  ASSERT_TRUE(WriteRaw(0x258, eight, 7));                       // set pose, DLC 7
  ASSERT_TRUE(WriteRaw(0x259, eight, 2));                       // command, DLC 2
  ASSERT_TRUE(WriteRaw(0x25A, eight, 0));                       // odometry, DLC 0
  ASSERT_TRUE(WriteRaw(0x300, eight, 8));                       // not an input ID
  ASSERT_TRUE(WriteRaw(0x258 | CAN_EFF_FLAG, eight, 8));        // 29-bit ID
  ASSERT_TRUE(WriteRaw(0x258 | CAN_RTR_FLAG, eight, 8));        // remote request
  ASSERT_TRUE(WriteRaw(CAN_ERR_FLAG | 0x40, eight, 8));         // error frame
  const uint8_t bad_theta[8] = {0, 0, 1, 0, 0, 2, 0x46, 0x51};  // 18001 * 0.01 deg
  ASSERT_TRUE(WriteRaw(0x258, bad_theta, 8));
  const uint8_t bad_command[1] = {0x02};
  ASSERT_TRUE(WriteRaw(0x259, bad_command, 1));
  bool clamped = false;
  ASSERT_TRUE(Write(EncodeOdometryFrame(0x25A, 10.5, 0.0, &clamped)));   // > max_speed 10 m/s
  ASSERT_TRUE(Write(EncodeOdometryFrame(0x25A, 0.0, -10.5, &clamped)));  // > max_yaw_rate 10 rad/s
  const uint8_t short_payload[2] = {1, 2};
  ASSERT_EQ(send(bus_.peer_fd(), short_payload, sizeof(short_payload), 0), 2);  // not a can_frame at all
  // ...and a good frame after them still gets through.
  ASSERT_TRUE(Write(EncodeOdometryFrame(0x25A, 1.0, 0.0, &clamped)));

  const InputApplyCounts n = applier_.PollAndApply(bus_.output(), 7.0, &localizer_);
  EXPECT_EQ(n.applied(), 1u);
  EXPECT_EQ(n.odometry, 1u);
  ASSERT_EQ(localizer_.calls.size(), 1u);
  EXPECT_NEAR(localizer_.calls[0].v, 1.0, 1e-6);
  const InputCounters& c = bus_.output()->input_counters();
  EXPECT_EQ(c.accepted, 1u);
  EXPECT_EQ(c.wrong_dlc, 3u);
  EXPECT_EQ(c.unknown_id, 5u);  // 0x300, extended, RTR, error frame, short read
  EXPECT_EQ(c.out_of_range, 4u);
  EXPECT_EQ(c.ignored(), 12u);
}

TEST_F(InputApplierTest, DisabledInputReadsNothing) {
  Open(false);
  ASSERT_TRUE(Write(EncodeCommandFrame(0x259, kCommandReinitialize)));
  EXPECT_FALSE(bus_.output()->input_enabled());
  EXPECT_EQ(applier_.PollAndApply(bus_.output(), 1.0, &localizer_).applied(), 0u);
  EXPECT_TRUE(localizer_.calls.empty());
  EXPECT_EQ(bus_.output()->input_counters().accepted + bus_.output()->input_counters().ignored(), 0u);
  // The frame is still in the socket: it was not read and thrown away.
  struct can_frame cf;
  EXPECT_EQ(recv(bus_.sink_fd(), &cf, sizeof(cf), MSG_PEEK | MSG_DONTWAIT), static_cast<ssize_t>(sizeof(cf)));
}

TEST_F(InputApplierTest, AFloodIsDrainedOverSeveralPollsInOrder) {
  Open(true);
  constexpr int kFrames = 150;  // > 2 polls of CanOutput::kMaxInputFramesPerPoll (64)
  bool clamped = false;
  for (int i = 0; i < kFrames; ++i) {
    ASSERT_TRUE(Write(EncodeOdometryFrame(0x25A, 0.001 * (i + 1), 0.0, &clamped)))
        << i << ": " << std::strerror(errno);
  }
  std::vector<uint64_t> per_poll;
  for (int poll = 0; poll < 5; ++poll) {
    per_poll.push_back(applier_.PollAndApply(bus_.output(), 100.0 + poll, &localizer_).odometry);
  }
  const std::vector<uint64_t> expected = {64, 64, 22, 0, 0};
  EXPECT_EQ(per_poll, expected);
  ASSERT_EQ(localizer_.calls.size(), static_cast<size_t>(kFrames));
  for (int i = 0; i < kFrames; ++i) {
    EXPECT_NEAR(localizer_.calls[i].v, 0.001 * (i + 1), 1e-9) << i;
    EXPECT_DOUBLE_EQ(localizer_.calls[i].stamp, 100.0 + i / 64) << i;  // one stamp per poll
  }
}

TEST_F(InputApplierTest, BeforeTheClockIsKnownOdometryIsDroppedAndTheNewestRequestHeld) {
  Open(true);
  bool clamped = false;
  ASSERT_TRUE(Write(EncodeOdometryFrame(0x25A, 0.3, 0.0, &clamped)));
  ASSERT_TRUE(Write(EncodeSetPoseFrame(0x258, Pose2(1.0, 2.0, 0.3), &clamped)));
  ASSERT_TRUE(Write(EncodeCommandFrame(0x259, kCommandReinitialize)));
  ASSERT_TRUE(Write(EncodeSetPoseFrame(0x258, Pose2(4.0, -5.0, -0.7), &clamped)));
  InputApplyCounts n = applier_.PollAndApply(bus_.output(), std::nan(""), &localizer_);
  EXPECT_EQ(n.applied(), 0u);
  EXPECT_EQ(n.odometry_no_clock, 1u);
  EXPECT_EQ(n.held, 3u);
  EXPECT_EQ(n.superseded, 2u);
  EXPECT_TRUE(applier_.has_held());
  EXPECT_TRUE(localizer_.calls.empty());
  // Still no clock: the request keeps waiting.
  EXPECT_EQ(applier_.PollAndApply(bus_.output(), std::nan(""), &localizer_).applied(), 0u);
  EXPECT_TRUE(applier_.has_held());

  // The first poll with a clock applies it first, stamped with that clock, then what came since.
  ASSERT_TRUE(Write(EncodeOdometryFrame(0x25A, 0.4, 0.0, &clamped)));
  n = applier_.PollAndApply(bus_.output(), 500.0, &localizer_);
  EXPECT_EQ(n.set_pose, 1u);
  EXPECT_EQ(n.odometry, 1u);
  EXPECT_FALSE(applier_.has_held());
  ASSERT_EQ(localizer_.calls.size(), 2u);
  EXPECT_EQ(localizer_.calls[0].kind, InputKind::kSetPose);
  EXPECT_NEAR(localizer_.calls[0].pose.x, 4.0, 1e-9);
  EXPECT_NEAR(localizer_.calls[0].pose.y, -5.0, 1e-9);
  EXPECT_NEAR(localizer_.calls[0].pose.theta, -0.7, DegToRad(0.005));  // 0.01 deg steps
  EXPECT_DOUBLE_EQ(localizer_.calls[0].stamp, 500.0);
  EXPECT_EQ(localizer_.calls[1].kind, InputKind::kOdometry);
  EXPECT_DOUBLE_EQ(localizer_.calls[1].stamp, 500.0);
  const InputApplyCounts& t = applier_.totals();
  EXPECT_EQ(t.set_pose, 1u);
  EXPECT_EQ(t.reinitialize, 0u);
  EXPECT_EQ(t.odometry_no_clock, 1u);
  EXPECT_EQ(t.held, 3u);
  // Applied once only.
  EXPECT_EQ(applier_.PollAndApply(bus_.output(), 500.05, &localizer_).applied(), 0u);
  EXPECT_EQ(localizer_.calls.size(), 2u);
}

TEST_F(InputApplierTest, AClosedOutputReadsNothing) {
  Open(true);
  ASSERT_TRUE(Write(EncodeCommandFrame(0x259, kCommandReinitialize)));
  ASSERT_TRUE(bus_.output()->Close().ok());
  EXPECT_EQ(applier_.PollAndApply(bus_.output(), 1.0, &localizer_).applied(), 0u);
  EXPECT_TRUE(localizer_.calls.empty());
}

}  // namespace
}  // namespace reflo::can
