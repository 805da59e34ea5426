// SocketCAN output: a raw CAN socket (PF_CAN, SOCK_RAW, CAN_RAW) written
// with non-blocking sends of `struct can_frame` (16 bytes).
//
// Never blocks the localizer:
//   - full transmit queue (ENOBUFS, EAGAIN): the frame is dropped and counted;
//   - interface down / bus-off (ENETDOWN, ENETUNREACH, EHOSTDOWN): dropped,
//     and further sends are skipped (dropped, counted) until a retry time
//     that backs off from initial_backoff_s to max_backoff_s;
//   - interface gone (ENODEV, ENXIO, EBADF, EPIPE, ...): the socket is closed
//     and re-opened with the same backoff, each attempt counted.
// The descriptor can be injected (FromDescriptor) so that tests use a
// socketpair where the kernel has no CAN support.
#ifndef REFLO_CAN_SOCKETCAN_SINK_H_
#define REFLO_CAN_SOCKETCAN_SINK_H_

#include <functional>
#include <memory>
#include <string>

#include "reflo/can/can_frame.h"
#include "reflo/can/can_sink.h"
#include "reflo/common/status.h"

namespace reflo::can {

struct SocketCanOptions {
  std::string iface;               // interface name, e.g. "can0" (1..15 characters)
  double initial_backoff_s = 0.1;  // s, first wait after the interface went down
  double max_backoff_s = 5.0;      // s, longest wait between retries (doubles up to this)

  Status Validate() const;
};

// Opens and binds a non-blocking raw CAN socket on iface. kNotFound when the
// interface does not exist, kUnavailable when the kernel has no CAN support
// or the interface is not a CAN interface, kInvalidInput for a bad name.
StatusOr<int> OpenCanRawSocket(const std::string& iface);

enum class ReceiveResult : uint8_t {
  kFrame = 0,  // *frame holds an 11-bit data frame
  kNone,       // nothing waiting
  kOther,      // a frame reflo does not take: 29-bit ID, RTR, error frame, wrong size
  kError,      // the socket failed (down, gone); Send() handles recovery
};

class SocketCanSink : public CanSink {
 public:
  using Clock = std::function<double()>;          // monotonic seconds
  using Opener = std::function<StatusOr<int>()>;  // a fresh descriptor, for re-opening
  // send(2) stand-in for tests that need errno values a socketpair cannot
  // produce (ENETDOWN); returns bytes written or -1 with errno set.
  using SendFn = std::function<long(int fd, const void* data, unsigned long size)>;

  static StatusOr<std::unique_ptr<SocketCanSink>> Open(const SocketCanOptions& options);
  // Takes ownership of fd. opener may be empty (then a vanished socket stays
  // closed); clock may be empty (steady_clock).
  static std::unique_ptr<SocketCanSink> FromDescriptor(int fd, const SocketCanOptions& options, Opener opener,
                                                       Clock clock, SendFn send = nullptr);
  ~SocketCanSink() override;
  SocketCanSink(const SocketCanSink&) = delete;
  SocketCanSink& operator=(const SocketCanSink&) = delete;

  SendResult Send(const CanFrame& frame, double stamp) override;
  // Non-blocking read of one frame from the bus (input frames).
  ReceiveResult Receive(CanFrame* frame);
  Status Close() override;
  const std::string& name() const override { return name_; }

  int fd() const { return fd_; }
  // errno of the last failed send (0 if none), for diagnostics.
  int last_errno() const { return last_errno_; }

 private:
  SocketCanSink(int fd, const SocketCanOptions& options, Opener opener, Clock clock, SendFn send);
  void ScheduleRetry(double now);
  bool Reopen(double now);

  const SocketCanOptions options_;
  const std::string name_;
  Opener opener_;
  Clock clock_;
  SendFn send_;  // empty: send(2) with MSG_DONTWAIT | MSG_NOSIGNAL
  int fd_ = -1;
  bool backing_off_ = false;
  double retry_at_ = 0.0;  // s, clock_ time of the next attempt
  double backoff_s_ = 0.0;
  int last_errno_ = 0;
};

}  // namespace reflo::can

#endif  // REFLO_CAN_SOCKETCAN_SINK_H_
