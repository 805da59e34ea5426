#include "reflo/live/r2000_driver.h"

#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>

#include "reflo/live/status_flags.h"

namespace reflo::live {
namespace {

constexpr double kDefaultScanPeriod = 0.05;  // s, before the first packet tells the frequency
constexpr double kReleaseTimeout = 1.0;      // s, best-effort calls on the way out

const char* PacketTypeArg(PacketType t) {
  switch (t) {
    case PacketType::kA: return "A";
    case PacketType::kB: return "B";
    case PacketType::kC: return "C";
  }
  return "C";
}

}  // namespace

StatusOr<Transport> ParseTransport(const std::string& text) {
  if (text == "tcp") return Transport::kTcp;
  if (text == "udp") return Transport::kUdp;
  return Status::InvalidInput("transport '" + text + "' is not tcp or udp");
}

const char* LinkStateName(LinkState s) {
  switch (s) {
    case LinkState::kStreaming: return "streaming";
    case LinkState::kSilent: return "silent";
    case LinkState::kReconnecting: return "reconnecting";
    case LinkState::kClosed: return "closed";
  }
  return "?";
}

Status R2000DriverOptions::Validate() const {
  HttpCommandOptions http{host, http_port, connect_timeout_s, connect_timeout_s};
  if (Status s = http.Validate(); !s.ok()) return s;
  if (start_angle < -1800000 || start_angle > 1800000) {
    return Status::InvalidInput("start_angle must be within +-1800000 (1/10000 deg)");
  }
  if (watchdog_timeout_ms < 2000) {
    return Status::InvalidInput("watchdog_timeout_ms must be >= 2000 (fed at most once per second)");
  }
  if (!(silence_scans >= 1.0)) return Status::InvalidInput("silence_scans must be >= 1");
  if (!(reconnect_after_s > 0.0)) return Status::InvalidInput("reconnect_after_s must be > 0");
  if (!(backoff_initial_s > 0.0) || backoff_max_s < backoff_initial_s) {
    return Status::InvalidInput("backoff: need 0 < backoff_initial_s <= backoff_max_s");
  }
  if (scan_frequency_hz < 0 || samples_per_scan < 0) return Status::InvalidInput("scan_frequency_hz and samples_per_scan must be >= 0");
  return Status::Ok();
}

R2000Driver::R2000Driver(const R2000DriverOptions& options, LogFn log, ScanAssembler::Sink sink)
    : options_(options),
      log_(std::move(log)),
      sink_(std::move(sink)),
      http_(HttpCommandOptions{options.host, options.http_port, options.connect_timeout_s,
                               options.connect_timeout_s}),
      assembler_([this](AssembledScan&& s) { OnScan(std::move(s)); }),
      rx_buffer_(1 << 16) {}

StatusOr<std::unique_ptr<R2000Driver>> R2000Driver::Connect(const R2000DriverOptions& options, LogFn log,
                                                            ScanAssembler::Sink sink) {
  if (Status s = options.Validate(); !s.ok()) return s;
  std::unique_ptr<R2000Driver> d(new R2000Driver(options, std::move(log), std::move(sink)));
  if (Status s = d->Handshake(); !s.ok()) return s;
  d->feeder_ = std::thread([p = d.get()] { p->FeederLoop(); });
  return d;
}

R2000Driver::~R2000Driver() { Close(); }

void R2000Driver::Log(LogLevel level, const std::string& msg) const {
  if (log_) log_(level, msg);
}

Status R2000Driver::Handshake() {
  auto info = http_.Command("get_protocol_info");
  if (!info.ok()) return info.status();
  ScannerInfo si;
  si.protocol_name = info->GetString("protocol_name");
  double major = 0, minor = 0;
  info->GetNumber("version_major", &major);
  info->GetNumber("version_minor", &minor);
  si.version_major = static_cast<int>(major);
  si.version_minor = static_cast<int>(minor);
  if (si.protocol_name != "pfsdp" || si.version_major != 1) {
    return Status::InvalidInput("scanner " + options_.host + ": protocol '" + si.protocol_name + "' version " +
                                std::to_string(si.version_major) + " is not pfsdp 1.x");
  }
  HttpArgs set;
  if (options_.scan_frequency_hz > 0) set.emplace_back("scan_frequency", std::to_string(options_.scan_frequency_hz));
  if (options_.samples_per_scan > 0) set.emplace_back("samples_per_scan", std::to_string(options_.samples_per_scan));
  if (!set.empty()) {
    auto r = http_.Command("set_parameter", set);
    if (!r.ok()) return r.status();
  }
  auto params = http_.Command("get_parameter",
                              {{"list", "scan_frequency;samples_per_scan;product;serial;revision_fw"}});
  if (!params.ok()) return params.status();
  params->GetNumber("scan_frequency", &si.scan_frequency_hz);
  double samples = 0;
  params->GetNumber("samples_per_scan", &samples);
  si.samples_per_scan = static_cast<int>(samples);
  si.product = params->GetString("product");
  si.serial = params->GetString("serial");
  si.firmware = params->GetString("revision_fw");
  if (options_.scan_frequency_hz > 0 && std::abs(si.scan_frequency_hz - options_.scan_frequency_hz) > 1e-6) {
    Log(LogLevel::kWarning, "scanner kept scan_frequency " + std::to_string(si.scan_frequency_hz) +
                                " Hz instead of " + std::to_string(options_.scan_frequency_hz));
  }

  const HttpArgs handle_opts = {{"packet_type", PacketTypeArg(options_.packet_type)},
                                {"start_angle", std::to_string(options_.start_angle)},
                                {"watchdog", "on"},
                                {"watchdogtimeout", std::to_string(options_.watchdog_timeout_ms)}};
  std::string handle;
  Fd fd;
  if (options_.transport == Transport::kTcp) {
    auto r = http_.Command("request_handle_tcp", handle_opts);
    if (!r.ok()) return r.status();
    handle = r->GetString("handle");
    double port = 0;
    if (handle.empty() || !r->GetNumber("port", &port) || port <= 0 || port > 65535) {
      if (!handle.empty()) http_.Command("release_handle", {{"handle", handle}});
      return Status::InvalidInput("scanner " + options_.host + ": request_handle_tcp reply lacks handle/port");
    }
    auto c = ConnectTcp(options_.host, static_cast<int>(port), options_.connect_timeout_s);
    if (!c.ok()) {
      http_.Command("release_handle", {{"handle", handle}});
      return Status::Unavailable("scanner data port: " + c.status().message());
    }
    fd = std::move(*c);
  } else {
    auto local = LocalAddressFor(options_.host, options_.http_port);
    if (!local.ok()) return local.status();
    int port = 0;
    auto u = BindUdp(*local, &port);
    if (!u.ok()) return u.status();
    HttpArgs args = {{"address", *local}, {"port", std::to_string(port)}};
    args.insert(args.end(), handle_opts.begin(), handle_opts.end());
    auto r = http_.Command("request_handle_udp", args);
    if (!r.ok()) return r.status();
    handle = r->GetString("handle");
    if (handle.empty()) return Status::InvalidInput("scanner " + options_.host + ": request_handle_udp reply lacks handle");
    fd = std::move(*u);
  }
  auto started = http_.Command("start_scanoutput", {{"handle", handle}});
  if (!started.ok()) {
    http_.Command("release_handle", {{"handle", handle}});
    return started.status();
  }
  SetNonBlocking(fd.get());
  data_fd_ = std::move(fd);
  {
    std::lock_guard<std::mutex> lock(mu_);
    handle_ = handle;
    info_ = si;
  }
  reassembler_.Reset();
  assembler_.Reset();
  ++counters_.handshakes;
  last_data_mono_ = MonoNow();
  silent_ = false;
  backoff_s_ = 0;
  state_ = LinkState::kStreaming;
  Log(LogLevel::kInfo, "scanner " + options_.host + ":" + std::to_string(options_.http_port) + " " + si.product +
                           " fw " + si.firmware + " pfsdp 1." + std::to_string(si.version_minor) + ", " +
                           std::to_string(si.scan_frequency_hz) + " Hz, " + std::to_string(si.samples_per_scan) +
                           " samples, handle " + handle + " (" +
                           (options_.transport == Transport::kTcp ? "tcp" : "udp") + ")");
  PublishCounters();
  return Status::Ok();
}

void R2000Driver::ReleaseHandle(bool stop_first) {
  std::string handle;
  {
    std::lock_guard<std::mutex> lock(mu_);
    handle.swap(handle_);
  }
  data_fd_.Close();
  if (handle.empty()) return;
  R2000HttpClient quick(HttpCommandOptions{options_.host, options_.http_port, kReleaseTimeout, kReleaseTimeout});
  if (stop_first) quick.Command("stop_scanoutput", {{"handle", handle}});
  // Best effort: after a scanner reboot the handle is gone anyway (error 120).
  quick.Command("release_handle", {{"handle", handle}});
  ++counters_.handles_released;
}

void R2000Driver::ScheduleReconnect(const std::string& why) {
  Log(LogLevel::kWarning, "scanner link lost (" + why + "); releasing the handle and reconnecting");
  assembler_.Flush();
  ReleaseHandle(true);
  state_ = LinkState::kReconnecting;
  backoff_s_ = options_.backoff_initial_s;
  next_attempt_mono_ = MonoNow() + backoff_s_;
}

void R2000Driver::TryReconnect() {
  const Status s = Handshake();
  if (s.ok()) {
    Log(LogLevel::kInfo, "scanner link restored");
    return;
  }
  ++counters_.failed_handshakes;
  // A failed attempt may have left nothing behind: Handshake releases its own handle.
  backoff_s_ = std::min(options_.backoff_max_s, std::max(options_.backoff_initial_s, backoff_s_ * 2.0));
  next_attempt_mono_ = MonoNow() + backoff_s_;
  Log(LogLevel::kWarning, "reconnect failed: " + s.message() + "; next attempt in " + std::to_string(backoff_s_) + " s");
}

void R2000Driver::Poll(double timeout_s) {
  if (closed_) return;
  const double deadline = MonoNow() + timeout_s;
  for (;;) {
    const double now = MonoNow();
    if (state_ == LinkState::kReconnecting) {
      if (now >= next_attempt_mono_) {
        TryReconnect();
      } else {
        const double wait = std::min(deadline, next_attempt_mono_) - now;
        if (wait > 0) std::this_thread::sleep_for(std::chrono::duration<double>(wait));
      }
      if (MonoNow() >= deadline || state_ == LinkState::kReconnecting) {
        PublishCounters();
        return;
      }
      continue;
    }
    double period = kDefaultScanPeriod;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (info_.scan_frequency_hz > 0) period = 1.0 / info_.scan_frequency_hz;
    }
    const double silence_at = last_data_mono_ + options_.silence_scans * period;
    const double wait_until = std::min(deadline, silent_ ? last_data_mono_ + options_.reconnect_after_s : silence_at);
    const int r = WaitReadable(data_fd_.get(), std::max(0.0, wait_until - now));
    if (r < 0) {
      ++counters_.disconnects;
      ScheduleReconnect("poll failed");
    } else if (r > 0) {
      if (options_.transport == Transport::kTcp) {
        ReadTcp();
      } else {
        ReadUdp();
      }
    } else {
      const double t = MonoNow();
      if (!silent_ && t >= silence_at) {
        silent_ = true;
        state_ = LinkState::kSilent;
        ++counters_.silences;
        assembler_.Flush();  // a scan cut short is still delivered, as partial
        Log(LogLevel::kWarning, "no scan data for " + std::to_string(t - last_data_mono_) + " s");
      }
      if (silent_ && t - last_data_mono_ >= options_.reconnect_after_s) {
        ScheduleReconnect("silent for " + std::to_string(t - last_data_mono_) + " s");
      }
    }
    if (MonoNow() >= deadline) break;
  }
  PublishCounters();
}

void R2000Driver::ReadTcp() {
  const ssize_t n = ::recv(data_fd_.get(), rx_buffer_.data(), rx_buffer_.size(), MSG_DONTWAIT);
  if (n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
    ++counters_.disconnects;
    ScheduleReconnect(n == 0 ? "data connection closed by the scanner" : std::string("recv: ") + std::strerror(errno));
    return;
  }
  if (n < 0) return;
  const double mono = MonoNow(), wall = WallNow();
  counters_.bytes += static_cast<uint64_t>(n);
  reassembler_.Feed(rx_buffer_.data(), static_cast<size_t>(n));
  while (reassembler_.Next(&packet_)) OnPacket(packet_, mono, wall);
  counters_.stream = reassembler_.counters();
}

void R2000Driver::ReadUdp() {
  for (int i = 0; i < 64; ++i) {
    const ssize_t n = ::recv(data_fd_.get(), rx_buffer_.data(), rx_buffer_.size(), MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return;
      ++counters_.disconnects;
      ScheduleReconnect(std::string("recv: ") + std::strerror(errno));
      return;
    }
    ++counters_.udp_datagrams;
    counters_.bytes += static_cast<uint64_t>(n);
    const ParseError e = ParsePacket(rx_buffer_.data(), static_cast<size_t>(n), &packet_);
    if (e != ParseError::kOk) {
      ++counters_.udp_malformed;
      continue;
    }
    OnPacket(packet_, MonoNow(), WallNow());
  }
}

void R2000Driver::OnPacket(const Packet& packet, double mono, double wall) {
  last_data_mono_ = mono;
  if (silent_) {
    silent_ = false;
    state_ = LinkState::kStreaming;
    Log(LogLevel::kInfo, "scan data resumed");
  }
  assembler_.Add(packet, mono, wall);
  counters_.assembler = assembler_.counters();
}

void R2000Driver::RereadParameters() {
  ++counters_.parameter_rereads;
  auto params = http_.Command("get_parameter", {{"list", "scan_frequency;samples_per_scan"}});
  if (!params.ok()) {
    Log(LogLevel::kWarning, "re-reading parameters failed: " + params.status().message());
    return;
  }
  std::lock_guard<std::mutex> lock(mu_);
  params->GetNumber("scan_frequency", &info_.scan_frequency_hz);
  double samples = 0;
  if (params->GetNumber("samples_per_scan", &samples)) info_.samples_per_scan = static_cast<int>(samples);
}

void R2000Driver::OnScan(AssembledScan&& scan) {
  const FlagDiagnosis d = DiagnoseStatusFlags(scan.status_flags);
  if (d.skipped_packets) ++counters_.skipped_packet_flags;
  switch (d.action) {
    case FlagAction::kUse: break;
    case FlagAction::kLog: ++counters_.flag_warning_scans; break;
    case FlagAction::kDegrade: ++counters_.flag_degraded_scans; break;
    case FlagAction::kDrop: ++counters_.flag_dropped_scans; break;
    case FlagAction::kDefect: ++counters_.flag_defect_scans; break;
  }
  if (d.action >= FlagAction::kDegrade) {
    Log(LogLevel::kWarning, "scan " + std::to_string(scan.scan_number) + " status flags: " + d.text);
  }
  if (d.new_settings) RereadParameters();
  double param_hz;
  {
    std::lock_guard<std::mutex> lock(mu_);
    param_hz = info_.scan_frequency_hz;
  }
  if (param_hz > 0 && std::abs(scan.scan_frequency_hz - param_hz) > 0.02 * param_hz) {
    if (counters_.frequency_mismatches++ == 0) {
      Log(LogLevel::kWarning, "scan frequency in the packets " + std::to_string(scan.scan_frequency_hz) +
                                  " Hz differs from the parameter " + std::to_string(param_hz) + " Hz");
    }
  }
  counters_.assembler = assembler_.counters();
  if (sink_) sink_(std::move(scan));
}

void R2000Driver::FeederLoop() {
  const double interval = std::max(1.0, options_.watchdog_timeout_ms / 4000.0);
  R2000HttpClient client(HttpCommandOptions{options_.host, options_.http_port, 1.0, 1.0});
  std::unique_lock<std::mutex> lock(feeder_mu_);
  while (!feeder_stop_) {
    feeder_cv_.wait_for(lock, std::chrono::duration<double>(interval), [this] { return feeder_stop_; });
    if (feeder_stop_) break;
    std::string handle;
    {
      std::lock_guard<std::mutex> l(mu_);
      handle = handle_;
    }
    if (handle.empty()) continue;
    lock.unlock();
    auto r = client.Command("feed_watchdog", {{"handle", handle}});
    lock.lock();
    if (r.ok()) {
      ++feeds_;
    } else {
      ++feed_failures_;
    }
  }
}

void R2000Driver::PublishCounters() {
  counters_.stream = reassembler_.counters();
  counters_.assembler = assembler_.counters();
  std::lock_guard<std::mutex> lock(mu_);
  shared_counters_ = counters_;
}

DriverCounters R2000Driver::counters() const {
  std::lock_guard<std::mutex> lock(mu_);
  DriverCounters c = shared_counters_;
  c.watchdog_feeds = feeds_.load();
  c.watchdog_feed_failures = feed_failures_.load();
  return c;
}

ScannerInfo R2000Driver::info() const {
  std::lock_guard<std::mutex> lock(mu_);
  return info_;
}

void R2000Driver::Close() {
  if (closed_) return;
  closed_ = true;
  {
    std::lock_guard<std::mutex> lock(feeder_mu_);
    feeder_stop_ = true;
  }
  feeder_cv_.notify_all();
  if (feeder_.joinable()) feeder_.join();
  assembler_.Flush();
  ReleaseHandle(true);
  state_ = LinkState::kClosed;
  PublishCounters();
}

}  // namespace reflo::live
