// Thin POSIX socket helpers with timeouts on every blocking step, and the two
// clocks of the live path.
#ifndef REFLO_LIVE_NET_H_
#define REFLO_LIVE_NET_H_

#include <cstdint>
#include <string>

#include "reflo/common/status.h"

namespace reflo::live {

double MonoNow();  // s, steady clock (latency, timeouts)
double WallNow();  // s, system clock since the epoch (host_stamp)

// A file descriptor closed on destruction.
class Fd {
 public:
  Fd() = default;
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() { Close(); }
  Fd(Fd&& o) noexcept : fd_(o.Release()) {}
  Fd& operator=(Fd&& o) noexcept;
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  bool valid() const { return fd_ >= 0; }
  int Release();
  void Close();

 private:
  int fd_ = -1;
};

// Resolves host (IPv4 literal or name) and connects with a timeout.
StatusOr<Fd> ConnectTcp(const std::string& host, int port, double timeout_s);
// Listens on 127.0.0.1:port (0: ephemeral); *bound_port receives the port.
StatusOr<Fd> ListenTcpLoopback(int port, int* bound_port);
// A UDP socket bound to local_ip:0; *bound_port receives the port.
StatusOr<Fd> BindUdp(const std::string& local_ip, int* bound_port);
// The local IPv4 address the kernel would use to reach host:port.
StatusOr<std::string> LocalAddressFor(const std::string& host, int port);
// Waits until fd is readable: 1 readable, 0 timeout, -1 error (EINTR = timeout).
int WaitReadable(int fd, double timeout_s);
bool SetNonBlocking(int fd);
// True for 127.0.0.0/8.
bool IsLoopbackAddress(const std::string& ipv4);

}  // namespace reflo::live

#endif  // REFLO_LIVE_NET_H_
