// A CAN bus for tests on a kernel without CAN: a CanOutput whose SocketCAN
// sink is one end of a socketpair; the test writes frames, laid out as the
// kernel's `struct can_frame`, into the other end.
#ifndef REFLO_TESTS_CAN_SOCKETPAIR_BUS_H_
#define REFLO_TESTS_CAN_SOCKETPAIR_BUS_H_

#include <gtest/gtest.h>
#include <linux/can.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <memory>
#include <utility>
#include <vector>

#include "reflo/can/can_output.h"
#include "reflo/can/socketcan_sink.h"

namespace reflo::can::testing {

class SocketpairBus {
 public:
  SocketpairBus() = default;
  ~SocketpairBus() {
    output_.reset();  // closes the sink's end
    if (peer_fd_ >= 0) close(peer_fd_);
  }
  SocketpairBus(const SocketpairBus&) = delete;
  SocketpairBus& operator=(const SocketpairBus&) = delete;

  // input_enabled: whether the output reads input frames. buffer_bytes > 0
  // enlarges both socket buffers (a flood of frames).
  ::testing::AssertionResult Open(bool input_enabled = true, int buffer_bytes = 0) {
    int fds[2];
    if (socketpair(AF_UNIX, SOCK_SEQPACKET, 0, fds) != 0) {
      return ::testing::AssertionFailure() << "socketpair: " << std::strerror(errno);
    }
    peer_fd_ = fds[1];
    if (buffer_bytes > 0) {
      setsockopt(fds[1], SOL_SOCKET, SO_SNDBUF, &buffer_bytes, sizeof(buffer_bytes));
      setsockopt(fds[0], SOL_SOCKET, SO_RCVBUF, &buffer_bytes, sizeof(buffer_bytes));
    }
    SocketCanOptions so;
    so.iface = "test0";
    std::vector<std::unique_ptr<CanSink>> sinks;
    auto sink = SocketCanSink::FromDescriptor(fds[0], so, nullptr, nullptr);
    sink_fd_ = sink->fd();
    sinks.push_back(std::move(sink));
    CanOutputOptions o;
    o.input.enabled = input_enabled;
    o.socketcan_iface = "test0";
    auto out = CanOutput::CreateWithSinks(o, std::move(sinks));
    if (!out.ok()) return ::testing::AssertionFailure() << out.status().message();
    output_ = std::move(out).value();
    return ::testing::AssertionSuccess();
  }

  CanOutput* output() { return output_.get(); }
  int sink_fd() const { return sink_fd_; }  // the output's end (peek at what it has not read)
  int peer_fd() const { return peer_fd_; }  // the test's end (write anything, even a non-frame)

  // Writes raw can_id (flags included) and payload as the kernel would deliver them.
  bool WriteRaw(canid_t can_id, const uint8_t* data, int dlc) {
    struct can_frame cf;
    std::memset(&cf, 0, sizeof(cf));
    cf.can_id = can_id;
    cf.can_dlc = static_cast<uint8_t>(dlc);
    std::memcpy(cf.data, data, static_cast<size_t>(dlc));
    return send(peer_fd_, &cf, sizeof(cf), MSG_DONTWAIT) == static_cast<ssize_t>(sizeof(cf));
  }
  bool Write(const CanFrame& f) { return WriteRaw(f.id, f.data.data(), f.dlc); }

 private:
  int peer_fd_ = -1;
  int sink_fd_ = -1;
  std::unique_ptr<CanOutput> output_;
};

}  // namespace reflo::can::testing

#endif  // REFLO_TESTS_CAN_SOCKETPAIR_BUS_H_
