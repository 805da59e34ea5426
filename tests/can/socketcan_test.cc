#include <fcntl.h>
#include <gtest/gtest.h>
#include <linux/can.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "reflo/can/socketcan_sink.h"
#include "test_util.h"

namespace reflo::can {
namespace {

using testing::Frame;

struct Pair {
  int sink = -1;  // handed to the sink (which closes it)
  int peer = -1;  // the "bus"
};

Pair MakePair(int type) {
  int fds[2];
  EXPECT_EQ(socketpair(AF_UNIX, type, 0, fds), 0) << std::strerror(errno);
  return Pair{fds[0], fds[1]};
}

SocketCanOptions Options() {
  SocketCanOptions o;
  o.iface = "test0";
  o.initial_backoff_s = 0.1;
  o.max_backoff_s = 0.4;
  return o;
}

TEST(SocketCanSinkTest, WritesExactStructCanFrameBytes) {
  Pair p = MakePair(SOCK_SEQPACKET);
  auto sink = SocketCanSink::FromDescriptor(p.sink, Options(), nullptr, nullptr);
  ASSERT_EQ(sink->Send(Frame(0x245, {0xFF, 0xFF, 0xFF, 0x8B, 0x00, 0x00, 0x14, 0x9B}), 0.0),
            SendResult::kSent);
  ASSERT_EQ(sink->Send(Frame(0x260, {1, 5, 1, 2}), 0.0), SendResult::kSent);

  uint8_t buf[64];
  ASSERT_EQ(recv(p.peer, buf, sizeof(buf), 0), 16);
  // can_id (host byte order, 32 bit), len, __pad, __res0, len8_dlc, data[8].
  uint32_t id;
  std::memcpy(&id, buf, 4);
  EXPECT_EQ(id, 0x245u);
  EXPECT_EQ(buf[4], 8);
  EXPECT_EQ(buf[5], 0);
  EXPECT_EQ(buf[6], 0);
  EXPECT_EQ(buf[7], 0);
  const uint8_t data[] = {0xFF, 0xFF, 0xFF, 0x8B, 0x00, 0x00, 0x14, 0x9B};
  EXPECT_EQ(std::memcmp(buf + 8, data, 8), 0);

  ASSERT_EQ(recv(p.peer, buf, sizeof(buf), 0), 16);
  struct can_frame cf;
  std::memcpy(&cf, buf, sizeof(cf));
  EXPECT_EQ(cf.can_id, 0x260u);
  EXPECT_EQ(cf.can_dlc, 4);
  const uint8_t status[] = {1, 5, 1, 2, 0, 0, 0, 0};  // unused data bytes are zero
  EXPECT_EQ(std::memcmp(cf.data, status, 8), 0);
  EXPECT_EQ(sink->counters().sent, 2u);
  close(p.peer);
}

TEST(SocketCanSinkTest, FullQueueDropsAndCountsWithoutBlocking) {
  Pair p = MakePair(SOCK_DGRAM);
  auto sink = SocketCanSink::FromDescriptor(p.sink, Options(), nullptr, nullptr);
  // The descriptor is blocking: only MSG_DONTWAIT keeps Send from hanging here.
  int sent = 0, dropped = 0;
  for (int i = 0; i < 100000 && dropped < 10; ++i) {
    const SendResult r = sink->Send(Frame(0x244, {0, 0, 0, 1}), 0.0);
    if (r == SendResult::kSent) ++sent;
    if (r == SendResult::kDroppedQueueFull) ++dropped;
  }
  EXPECT_GT(sent, 0);
  EXPECT_EQ(dropped, 10);
  EXPECT_EQ(sink->counters().dropped_queue_full, 10u);
  EXPECT_EQ(sink->counters().sent, static_cast<uint64_t>(sent));
  EXPECT_TRUE(sink->last_errno() == EAGAIN || sink->last_errno() == ENOBUFS) << sink->last_errno();
  // Drain the "bus": sending works again, and the recovery is counted.
  uint8_t buf[16];
  while (recv(p.peer, buf, sizeof(buf), MSG_DONTWAIT) > 0) {
  }
  EXPECT_EQ(sink->Send(Frame(0x244, {0, 0, 0, 1}), 0.0), SendResult::kSent);
  EXPECT_EQ(sink->counters().recoveries, 1u);
  close(p.peer);
}

TEST(SocketCanSinkTest, BusDownBacksOffThenRecovers) {
  Pair p = MakePair(SOCK_SEQPACKET);
  double now = 100.0;
  int calls = 0;
  bool down = true;
  auto fake_send = [&](int fd, const void* data, unsigned long size) -> long {
    ++calls;
    if (down) {
      errno = ENETDOWN;
      return -1;
    }
    return send(fd, data, size, MSG_DONTWAIT);
  };
  auto sink = SocketCanSink::FromDescriptor(
      p.sink, Options(), nullptr, [&] { return now; }, fake_send);
  EXPECT_EQ(sink->Send(Frame(0x260, {1}), 0.0), SendResult::kDroppedBusDown);
  EXPECT_EQ(calls, 1);
  // Within the 0.1 s backoff the socket is not touched.
  now += 0.05;
  EXPECT_EQ(sink->Send(Frame(0x260, {1}), 0.0), SendResult::kDroppedBusDown);
  EXPECT_EQ(calls, 1);
  // Retry after 0.1 s fails: the backoff doubles to 0.2 s.
  now += 0.06;
  EXPECT_EQ(sink->Send(Frame(0x260, {1}), 0.0), SendResult::kDroppedBusDown);
  EXPECT_EQ(calls, 2);
  now += 0.15;
  EXPECT_EQ(sink->Send(Frame(0x260, {1}), 0.0), SendResult::kDroppedBusDown);
  EXPECT_EQ(calls, 2);
  now += 0.06;  // 0.21 s after the last try
  EXPECT_EQ(sink->Send(Frame(0x260, {1}), 0.0), SendResult::kDroppedBusDown);
  EXPECT_EQ(calls, 3);
  // Doubling stops at max_backoff_s (0.4 s).
  for (int i = 0; i < 5; ++i) {
    now += 0.41;
    sink->Send(Frame(0x260, {1}), 0.0);
  }
  EXPECT_EQ(calls, 8);
  // The interface comes back up.
  down = false;
  now += 0.41;
  EXPECT_EQ(sink->Send(Frame(0x260, {1}), 0.0), SendResult::kSent);
  EXPECT_EQ(sink->Send(Frame(0x260, {2}), 0.0), SendResult::kSent);
  EXPECT_EQ(sink->counters().sent, 2u);
  EXPECT_EQ(sink->counters().dropped_bus_down, 10u);
  EXPECT_EQ(sink->counters().recoveries, 1u);
  EXPECT_EQ(sink->counters().reopen_attempts, 0u);  // the socket itself stayed valid
  // After a success the next failure starts again at the initial backoff.
  down = true;
  sink->Send(Frame(0x260, {1}), 0.0);
  down = false;
  now += 0.11;
  EXPECT_EQ(sink->Send(Frame(0x260, {1}), 0.0), SendResult::kSent);
  close(p.peer);
}

TEST(SocketCanSinkTest, VanishedSocketIsReopened) {
  Pair first = MakePair(SOCK_SEQPACKET);
  double now = 0.0;
  int opens = 0;
  bool can_open = false;
  int new_peer = -1;
  auto opener = [&]() -> StatusOr<int> {
    ++opens;
    if (!can_open) return Status::NotFound("interface gone");
    Pair p = MakePair(SOCK_SEQPACKET);
    new_peer = p.peer;
    return p.sink;
  };
  auto sink = SocketCanSink::FromDescriptor(first.sink, Options(), opener, [&] { return now; });
  ASSERT_EQ(sink->Send(Frame(0x260, {1}), 0.0), SendResult::kSent);
  close(first.peer);  // the device disappears: EPIPE
  EXPECT_EQ(sink->Send(Frame(0x260, {1}), 0.0), SendResult::kDroppedBusDown);
  EXPECT_EQ(sink->fd(), -1);
  EXPECT_EQ(opens, 0);
  now += 0.11;
  EXPECT_EQ(sink->Send(Frame(0x260, {1}), 0.0), SendResult::kDroppedBusDown);  // re-open fails
  EXPECT_EQ(opens, 1);
  now += 0.1;  // backoff is now 0.2 s: too early
  sink->Send(Frame(0x260, {1}), 0.0);
  EXPECT_EQ(opens, 1);
  can_open = true;
  now += 0.11;
  EXPECT_EQ(sink->Send(Frame(0x260, {7}), 0.0), SendResult::kSent);
  EXPECT_EQ(opens, 2);
  EXPECT_EQ(sink->counters().reopen_attempts, 2u);
  EXPECT_EQ(sink->counters().reopened, 1u);
  struct can_frame cf;
  ASSERT_EQ(recv(new_peer, &cf, sizeof(cf), 0), 16);
  EXPECT_EQ(cf.data[0], 7);
  close(new_peer);
}

TEST(SocketCanSinkTest, OtherErrorsAreCounted) {
  Pair p = MakePair(SOCK_SEQPACKET);
  auto fake_send = [](int, const void*, unsigned long) -> long {
    errno = EINVAL;
    return -1;
  };
  auto sink = SocketCanSink::FromDescriptor(p.sink, Options(), nullptr, nullptr, fake_send);
  EXPECT_EQ(sink->Send(Frame(0x260, {1}), 0.0), SendResult::kDroppedError);
  auto short_send = [](int, const void*, unsigned long) -> long { return 8; };
  Pair q = MakePair(SOCK_SEQPACKET);
  auto sink2 = SocketCanSink::FromDescriptor(q.sink, Options(), nullptr, nullptr, short_send);
  EXPECT_EQ(sink2->Send(Frame(0x260, {1}), 0.0), SendResult::kDroppedError);
  EXPECT_EQ(sink->counters().dropped_error, 1u);
  close(p.peer);
  close(q.peer);
}

TEST(SocketCanSinkTest, ReceivesInputFrames) {
  Pair p = MakePair(SOCK_SEQPACKET);
  auto sink = SocketCanSink::FromDescriptor(p.sink, Options(), nullptr, nullptr);
  CanFrame f;
  EXPECT_EQ(sink->Receive(&f), ReceiveResult::kNone);
  struct can_frame cf;
  std::memset(&cf, 0, sizeof(cf));
  cf.can_id = 0x259;
  cf.can_dlc = 1;
  cf.data[0] = 1;
  ASSERT_EQ(send(p.peer, &cf, sizeof(cf), 0), 16);
  ASSERT_EQ(sink->Receive(&f), ReceiveResult::kFrame);
  EXPECT_EQ(f, Frame(0x259, {1}));
  cf.can_id = 0x12345 | CAN_EFF_FLAG;
  ASSERT_EQ(send(p.peer, &cf, sizeof(cf), 0), 16);
  EXPECT_EQ(sink->Receive(&f), ReceiveResult::kOther);
  cf.can_id = 0x259 | CAN_RTR_FLAG;
  ASSERT_EQ(send(p.peer, &cf, sizeof(cf), 0), 16);
  EXPECT_EQ(sink->Receive(&f), ReceiveResult::kOther);
  cf.can_id = 0x259;
  cf.can_dlc = 12;
  ASSERT_EQ(send(p.peer, &cf, sizeof(cf), 0), 16);
  EXPECT_EQ(sink->Receive(&f), ReceiveResult::kOther);
  ASSERT_EQ(send(p.peer, &cf, 5, 0), 5);
  EXPECT_EQ(sink->Receive(&f), ReceiveResult::kOther);
  EXPECT_EQ(sink->Receive(&f), ReceiveResult::kNone);
  close(p.peer);
}

TEST(SocketCanOpenTest, MissingInterfaceIsAClearError) {
  StatusOr<int> fd = OpenCanRawSocket("nosuchcan7");
  ASSERT_FALSE(fd.ok());
  EXPECT_EQ(fd.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(fd.status().ExitCode(), 2);
  EXPECT_NE(fd.status().message().find("nosuchcan7"), std::string::npos);
  SocketCanOptions o;
  o.iface = "nosuchcan7";
  EXPECT_EQ(SocketCanSink::Open(o).status().code(), StatusCode::kNotFound);
}

TEST(SocketCanOpenTest, NonCanInterfaceIsUnavailable) {
  // "lo" exists everywhere but is no CAN interface (and this machine's kernel has no PF_CAN).
  StatusOr<int> fd = OpenCanRawSocket("lo");
  ASSERT_FALSE(fd.ok());
  EXPECT_EQ(fd.status().code(), StatusCode::kUnavailable) << fd.status().message();
  EXPECT_EQ(fd.status().ExitCode(), 2);
}

TEST(SocketCanOpenTest, BadNamesAndOptions) {
  EXPECT_EQ(OpenCanRawSocket("").status().code(), StatusCode::kInvalidInput);
  EXPECT_EQ(OpenCanRawSocket("a-name-far-too-long").status().code(), StatusCode::kInvalidInput);
  SocketCanOptions o;
  o.iface = "can0";
  o.initial_backoff_s = 0.0;
  EXPECT_FALSE(o.Validate().ok());
  o.initial_backoff_s = 1.0;
  o.max_backoff_s = 0.5;
  EXPECT_FALSE(o.Validate().ok());
}

TEST(SocketCanVcanTest, RealVcan0) {
  if (if_nametoindex("vcan0") == 0) GTEST_SKIP() << "no vcan0: kernel has no CAN support";
  SocketCanOptions o;
  o.iface = "vcan0";
  auto sink = SocketCanSink::Open(o);
  ASSERT_TRUE(sink.ok()) << sink.status().message();
  StatusOr<int> listener = OpenCanRawSocket("vcan0");
  ASSERT_TRUE(listener.ok()) << listener.status().message();
  ASSERT_EQ((*sink)->Send(Frame(0x245, {0xFF, 0xFF, 0xFF, 0x8B, 0, 0, 0x14, 0x9B}), 0.0), SendResult::kSent);
  struct can_frame cf;
  ssize_t n = -1;
  for (int i = 0; i < 100 && n < 0; ++i) {
    n = recv(*listener, &cf, sizeof(cf), MSG_DONTWAIT);
    if (n < 0) usleep(1000);
  }
  ASSERT_EQ(n, 16);
  EXPECT_EQ(cf.can_id, 0x245u);
  EXPECT_EQ(cf.can_dlc, 8);
  EXPECT_EQ(cf.data[3], 0x8B);
  close(*listener);
}

}  // namespace
}  // namespace reflo::can
