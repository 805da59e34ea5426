// The R2000 client: the PFSDP session (protocol check, parameters, TCP or UDP
// handle, start/stop, watchdog fed from its own timer thread, release on every
// exit path and before reconnecting), packet reception with timeouts, scan
// assembly, silence detection and reconnection with backoff.
#ifndef REFLO_LIVE_R2000_DRIVER_H_
#define REFLO_LIVE_R2000_DRIVER_H_

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "reflo/common/status.h"
#include "reflo/live/http_client.h"
#include "reflo/live/net.h"
#include "reflo/live/packet.h"
#include "reflo/live/scan_assembler.h"
#include "reflo/live/stream_reassembler.h"

namespace reflo::live {

enum class Transport { kTcp, kUdp };
StatusOr<Transport> ParseTransport(const std::string& text);

enum class LogLevel { kInfo, kWarning, kError };
using LogFn = std::function<void(LogLevel, const std::string&)>;

struct R2000DriverOptions {
  std::string host;                    // scanner address, from configuration only
  int http_port = 80;                  // HTTP command port
  Transport transport = Transport::kTcp;
  PacketType packet_type = PacketType::kC;  // C carries the amplitude reflectors need
  int start_angle = -1800000;          // 1/10000 deg
  int watchdog_timeout_ms = 10000;     // ms; the feeder runs every max(1 s, timeout/4)
  double connect_timeout_s = 3.0;      // s, every HTTP request and the TCP data connect
  double silence_scans = 2.0;          // scan periods without a packet = silence
  double reconnect_after_s = 1.0;      // s of silence after which the session is rebuilt
  double backoff_initial_s = 0.5;      // s, first retry delay (pf_driver retries every 500 ms)
  double backoff_max_s = 5.0;          // s, longest retry delay
  int scan_frequency_hz = 0;           // Hz to set at start-up; 0 leaves the scanner's value
  int samples_per_scan = 0;            // to set at start-up; 0 leaves the scanner's value
  Status Validate() const;
};

struct ScannerInfo {
  std::string protocol_name;
  int version_major = 0;
  int version_minor = 0;
  double scan_frequency_hz = 0;  // parameter as read back
  int samples_per_scan = 0;
  std::string product, serial, firmware;
};

struct DriverCounters {
  StreamCounters stream;            // TCP only
  AssemblerCounters assembler;
  uint64_t udp_datagrams = 0;
  uint64_t udp_malformed = 0;       // datagrams that failed ParsePacket
  uint64_t bytes = 0;
  uint64_t handshakes = 0;          // successful sessions (1 + reconnects)
  uint64_t failed_handshakes = 0;
  uint64_t silences = 0;            // episodes of no data for silence_scans periods
  uint64_t disconnects = 0;         // data socket closed or failed
  uint64_t handles_released = 0;
  uint64_t watchdog_feeds = 0;
  uint64_t watchdog_feed_failures = 0;
  uint64_t flag_dropped_scans = 0;  // new_settings / invalid_data / unstable_rotation
  uint64_t flag_warning_scans = 0;
  uint64_t flag_degraded_scans = 0;
  uint64_t flag_defect_scans = 0;
  uint64_t skipped_packet_flags = 0;
  uint64_t parameter_rereads = 0;
  uint64_t frequency_mismatches = 0;  // scans whose header frequency differs from the parameter
};

enum class LinkState { kStreaming, kSilent, kReconnecting, kClosed };
const char* LinkStateName(LinkState s);

class R2000Driver {
 public:
  // Runs the first handshake; kUnavailable when the scanner cannot be reached,
  // kInvalidInput when it refuses (wrong protocol, bad parameter).
  static StatusOr<std::unique_ptr<R2000Driver>> Connect(const R2000DriverOptions& options, LogFn log,
                                                       ScanAssembler::Sink sink);
  ~R2000Driver();
  R2000Driver(const R2000Driver&) = delete;
  R2000Driver& operator=(const R2000Driver&) = delete;

  // Waits up to timeout_s for data and delivers assembled scans to the sink
  // (on this thread). Detects silence and rebuilds the session when needed;
  // never blocks much longer than timeout_s (reconnect attempts are bounded by
  // connect_timeout_s).
  void Poll(double timeout_s);
  // stop_scanoutput + release_handle, stop the feeder. Idempotent.
  void Close();

  DriverCounters counters() const;
  LinkState state() const { return state_.load(); }
  ScannerInfo info() const;
  double seconds_since_data() const { return MonoNow() - last_data_mono_; }

 private:
  R2000Driver(const R2000DriverOptions& options, LogFn log, ScanAssembler::Sink sink);
  Status Handshake();
  void ReleaseHandle(bool stop_first);
  void ScheduleReconnect(const std::string& why);
  void TryReconnect();
  void ReadTcp();
  void ReadUdp();
  void OnPacket(const Packet& packet, double mono, double wall);
  void OnScan(AssembledScan&& scan);
  void RereadParameters();
  void FeederLoop();
  void PublishCounters();
  void Log(LogLevel level, const std::string& msg) const;

  R2000DriverOptions options_;
  LogFn log_;
  ScanAssembler::Sink sink_;
  R2000HttpClient http_;
  StreamReassembler reassembler_;
  ScanAssembler assembler_;
  Packet packet_;
  std::vector<uint8_t> rx_buffer_;
  Fd data_fd_;

  mutable std::mutex mu_;  // guards handle_, info_, shared_counters_
  std::string handle_;
  ScannerInfo info_;
  DriverCounters counters_;         // receive thread only
  DriverCounters shared_counters_;  // snapshot for other threads
  std::atomic<uint64_t> feeds_{0}, feed_failures_{0};

  std::atomic<LinkState> state_{LinkState::kReconnecting};
  double last_data_mono_ = 0;
  double next_attempt_mono_ = 0;
  double backoff_s_ = 0;
  bool silent_ = false;
  bool closed_ = false;

  std::thread feeder_;
  std::mutex feeder_mu_;
  std::condition_variable feeder_cv_;
  bool feeder_stop_ = false;
};

}  // namespace reflo::live

#endif  // REFLO_LIVE_R2000_DRIVER_H_
