// A protocol-faithful fake R2000 on loopback (r2000-protocol.md section 7):
// the HTTP command table with its parameter store, handles with a limit, error
// codes and HTTP statuses; scan data over TCP (a listener per handle) or UDP
// (to 127.0.0.0/8 only) from a scan source (simulator or scan log), at real
// time or as fast as the client reads; a watchdog per handle; and seeded,
// deterministic fault injection.
#ifndef REFLO_LIVE_FAKE_R2000_H_
#define REFLO_LIVE_FAKE_R2000_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "reflo/common/status.h"
#include "reflo/core/types.h"

namespace reflo::live {

struct FakeFaults {
  double drop = 0.0;               // probability per packet of not sending it
  double reorder = 0.0;            // probability per packet of swapping it with the next
  double bad_magic = 0.0;          // probability per packet of corrupting bytes 0-1
  double garbage = 0.0;            // probability per packet of sending random bytes before it
  double truncate = 0.0;           // probability per packet: UDP sends a prefix; TCP sends a prefix and closes
  bool header60 = false;           // 60-byte headers (older firmware) instead of 76
  bool watchdog_expiry = false;    // the first handle's feeds are ignored, so its watchdog expires
  double disconnect_after_s = 0.0; // s of output after which all handles vanish and HTTP is refused; 0: never
  double disconnect_for_s = 2.0;   // s the scanner stays away
  // A scanner that goes away again and again: every disconnect_every_s of SCAN
  // time (the stamps of the scans served since output (re)started, not wall
  // time: at rate 0 far faster) all handles vanish and HTTP is refused for
  // disconnect_every_for_s of wall time; then it serves again, to new handles.
  // 0: never. time_scale does not apply (the period is not on the wall clock).
  double disconnect_every_s = 0.0;
  double disconnect_every_for_s = 2.0;
  double scan_hz = 0.0;            // Hz actually sent (and put in the packets); 0: the parameter
  uint32_t status_bits = 0;        // status_flags set on every 10th scan (scan 5, 15, ...)
  bool scan_number_wrap = false;   // scan numbers start at 65530
  int http_error = 0;              // the first request_handle_* answers with this error_code
  // The disconnect is a reboot: no scans while away (the vehicle waits), the
  // scanner's clock restarts at 1 s when it is back, and the output resumes at
  // the scan rate (a plain disconnect sends the scans it held back in a burst).
  bool reboot = false;
  double clock_jump_after_s = 0.0; // s of output after which the scanner's clock steps; 0: never
  double clock_jump_s = 0.0;       // s, the step (> 0 forward, < 0 back), as an NTP sync makes it
  // Multiplies the times of the schedule above (disconnect_after_s,
  // disconnect_for_s, clock_jump_after_s): 0.5 plays a 20 s outage in 10 s.
  double time_scale = 1.0;
};

// "drop:0.01,reorder:0.01,bad_magic:0.01,garbage:0.01,truncate:0.001,header60,
//  watchdog_expiry,disconnect_after:5[:2],disconnect_every:300[:2],scan_hz:19,status_bits:0x1e,wrap,http_error:240,
//  reboot,clock_jump:5:-2,time_scale:0.5"
StatusOr<FakeFaults> ParseFaults(const std::string& spec);

// Fills the next scan; Ok, EndOfData at the end, or an error.
using ScanSource = std::function<Status(Scan*)>;

struct FakeR2000Options {
  int http_port = 0;       // 0: ephemeral (see FakeR2000::http_port())
  double rate = 1.0;       // real-time factor; 0: as fast as the client reads (no drops)
  int max_handles = 3;     // further request_handle_* get error 240
  int version_minor = 1;   // pfsdp 1.x; >= 1 accepts "feedwdg\x04" on TCP
  uint64_t seed = 1;       // fault injection
  FakeFaults faults;
  Status Validate() const;
};

struct FakeCounters {
  uint64_t http_requests = 0;
  uint64_t scans_read = 0;          // from the source
  uint64_t scans_sent = 0;          // scan x handle
  uint64_t packets_sent = 0;
  uint64_t packets_dropped = 0;     // by the drop fault
  uint64_t packets_reordered = 0;
  uint64_t packets_corrupted = 0;   // bad magic
  uint64_t garbage_runs = 0;
  uint64_t packets_truncated = 0;
  uint64_t packets_overflowed = 0;  // client too slow: the scanner skipped them
  uint64_t handles_created = 0;
  uint64_t handles_released = 0;
  uint64_t handles_expired = 0;     // watchdog
  uint64_t handles_active = 0;
  uint64_t feeds = 0;
  uint64_t disconnects = 0;         // disconnect fault episodes (disconnect_after and disconnect_every)
  bool source_exhausted = false;
};

class FakeR2000 {
 public:
  FakeR2000(const FakeR2000Options& options, ScanSource source);
  ~FakeR2000();
  FakeR2000(const FakeR2000&) = delete;
  FakeR2000& operator=(const FakeR2000&) = delete;

  // Binds 127.0.0.1 and starts serving; kUnavailable when the port is taken.
  Status Start();
  void Stop();
  int http_port() const;
  FakeCounters counters() const;

  class Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace reflo::live

#endif  // REFLO_LIVE_FAKE_R2000_H_
