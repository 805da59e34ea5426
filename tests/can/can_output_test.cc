#include "reflo/can/can_output.h"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include "reflo/can/can_log.h"
#include "reflo/can/socketcan_sink.h"
#include "test_util.h"

namespace reflo::can {
namespace {

using testing::Frame;
using testing::TempDir;

// A sink that drops every other frame as if the queue were full.
class FlakySink : public CanSink {
 public:
  SendResult Send(const CanFrame&, double) override {
    return Count(++n_ % 2 ? SendResult::kSent : SendResult::kDroppedQueueFull);
  }
  const std::string& name() const override { return name_; }

 private:
  int n_ = 0;
  const std::string name_ = "flaky";
};

LocalizationResult Result(double stamp, double x) {
  LocalizationResult r;
  r.stamp = stamp;
  r.status = NavStatus::kGood;
  r.T_map_vehicle = Pose2(x, 0.5, 0.1);
  return r;
}

TEST(CanOutputTest, PublishesOneCycleToEverySink) {
  std::vector<std::unique_ptr<CanSink>> sinks;
  auto memory = std::make_unique<MemorySink>();
  MemorySink* mem = memory.get();
  sinks.push_back(std::move(memory));
  sinks.push_back(std::make_unique<FlakySink>());
  CanOutputOptions o;
  o.extensions.quality.enabled = true;
  auto out = CanOutput::CreateWithSinks(o, std::move(sinks));
  ASSERT_TRUE(out.ok()) << out.status().message();
  (*out)->Publish(Result(1.05, 1.0));
  (*out)->Publish(Result(1.10, 1.1));
  ASSERT_EQ(mem->entries().size(), 8u);
  EXPECT_EQ(mem->entries()[0].frame.id, 0x260u);
  EXPECT_EQ(mem->entries()[1].frame.id, 0x245u);
  EXPECT_EQ(mem->entries()[2].frame.id, 0x244u);
  EXPECT_EQ(mem->entries()[3].frame.id, 0x250u);
  EXPECT_DOUBLE_EQ(mem->entries()[4].stamp, 1.10);
  const CanOutputCounters c = (*out)->counters();
  EXPECT_EQ(c.cycles, 2u);
  EXPECT_EQ(c.frames, 8u);
  EXPECT_EQ(c.sinks.sent, 12u);
  EXPECT_EQ(c.sinks.dropped_queue_full, 4u);
  const std::string summary = (*out)->Summary();
  EXPECT_NE(summary.find("flaky sent 4 dropped 4 (queue full 4"), std::string::npos) << summary;
  EXPECT_TRUE((*out)->Close().ok());
  (*out)->Publish(Result(1.15, 1.2));  // after Close: ignored
  EXPECT_EQ(mem->entries().size(), 8u);
}

TEST(CanOutputTest, CandumpLogDecodesBack) {
  const std::string path = TempDir("output") + "/poses.log";
  CanOutputOptions o;
  o.candump_path = path;
  auto out = CanOutput::Create(o);
  ASSERT_TRUE(out.ok()) << out.status().message();
  for (int k = 0; k < 20; ++k) (*out)->Publish(Result(1700000000.0 + 0.05 * k, 0.001 * k));
  ASSERT_TRUE((*out)->Close().ok());
  StatusOr<CanLogContents> log = DecodeCanLogFile(path, CanLogOptions());
  ASSERT_TRUE(log.ok()) << log.status().message();
  ASSERT_EQ(log->cycles.size(), 20u);
  EXPECT_EQ(log->bad_lines, 0);
  for (int k = 0; k < 20; ++k) {
    EXPECT_EQ(log->cycles[k].position.x_mm, k);
    EXPECT_NEAR(log->cycles[k].stamp, 1700000000.0 + 0.05 * k, 1e-6);
  }
}

TEST(CanOutputTest, OptionErrors) {
  CanOutputOptions o;
  o.sorla.device_id = 0;
  EXPECT_EQ(CanOutput::Create(o).status().code(), StatusCode::kInvalidInput);
  o = CanOutputOptions();
  o.socketcan_iface = "nosuchcan7";
  auto missing = CanOutput::Create(o);
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(missing.status().ExitCode(), 2);
  o = CanOutputOptions();
  o.input.enabled = true;
  EXPECT_NE(CanOutput::Create(o).status().message().find("SocketCAN interface"), std::string::npos);
  o.socketcan_iface = "can0";
  o.extensions.quality.enabled = true;
  o.extensions.quality.id = 0x258;
  EXPECT_NE(o.Validate().message().find("output and an input"), std::string::npos);
  o = CanOutputOptions();
  o.candump_path = "/nonexistent-dir/x.log";
  EXPECT_FALSE(CanOutput::Create(o).ok());
}

TEST(CanOutputTest, PollInputReadsTheSocketCanSink) {
  int fds[2];
  ASSERT_EQ(socketpair(AF_UNIX, SOCK_SEQPACKET, 0, fds), 0);
  SocketCanOptions so;
  so.iface = "test0";
  std::vector<std::unique_ptr<CanSink>> sinks;
  sinks.push_back(SocketCanSink::FromDescriptor(fds[0], so, nullptr, nullptr));
  CanOutputOptions o;
  o.input.enabled = true;
  o.socketcan_iface = "test0";
  auto out = CanOutput::CreateWithSinks(o, std::move(sinks));
  ASSERT_TRUE(out.ok()) << out.status().message();

  auto write = [&](const CanFrame& f) {
    uint8_t buf[16] = {};
    buf[0] = static_cast<uint8_t>(f.id);  // little-endian host (x86, arm)
    buf[1] = static_cast<uint8_t>(f.id >> 8);
    buf[4] = f.dlc;
    for (int i = 0; i < 8; ++i) buf[8 + i] = f.data[i];
    ASSERT_EQ(send(fds[1], buf, sizeof(buf), 0), 16);
  };
  bool clamped;
  write(EncodeCommandFrame(0x259, kCommandReinitialize));
  write(Frame(0x259, {9}));  // bad command: counted
  write(EncodeOdometryFrame(0x25A, 0.5, 0.1, &clamped));
  std::vector<InputCommand> commands;
  commands.reserve(8);
  EXPECT_EQ((*out)->PollInput(3.0, &commands), 2);
  EXPECT_EQ(commands[0].kind, InputKind::kReinitialize);
  EXPECT_EQ(commands[1].kind, InputKind::kOdometry);
  EXPECT_DOUBLE_EQ(commands[1].odometry.stamp, 3.0);
  EXPECT_EQ((*out)->input_counters().out_of_range, 1u);
  EXPECT_EQ((*out)->PollInput(3.1, &commands), 0);
  EXPECT_TRUE(commands.empty());
  close(fds[1]);
}

}  // namespace
}  // namespace reflo::can
