#include "reflo/live/fake_r2000.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>
#include <vector>

#include <httplib.h>

#include "reflo/core/pose2.h"
#include "reflo/live/http_client.h"
#include "reflo/live/net.h"
#include "reflo/live/packet.h"
#include "reflo/live/status_flags.h"

namespace reflo::live {
namespace {

constexpr size_t kFullPacketBytes = 1404;       // a full packet on the real device
constexpr size_t kTcpBufferLimit = 256 * 1024;  // per-handle send backlog before packets are skipped
constexpr size_t kFastModeBacklog = 32 * 1024;  // rate 0: produce only when the client keeps up
const char kFeedWatchdog[8] = {'f', 'e', 'e', 'd', 'w', 'd', 'g', '\x04'};

struct Param {
  std::string value;
  bool read_only = false;
  bool numeric = false;
};

std::map<std::string, Param> DefaultParameters() {
  std::map<std::string, Param> p;
  auto ro = [&](const std::string& k, const std::string& v, bool num) { p[k] = Param{v, true, num}; };
  auto rw = [&](const std::string& k, const std::string& v, bool num) { p[k] = Param{v, false, num}; };
  ro("device_family", "3", true);
  ro("vendor", "Pepperl+Fuchs (reflo fake)", false);
  ro("product", "R2000 (reflo fake-r2000)", false);
  ro("part", "000000", false);
  ro("serial", "fake-0001", false);
  ro("revision_fw", "fake-1.0", false);
  ro("revision_hw", "fake", false);
  ro("radial_range_min", "0.1", true);
  ro("radial_range_max", "30.0", true);
  ro("angular_fov", "360.0", true);
  ro("scan_frequency_measured", "20.0", true);
  ro("status_flags", "0", true);
  ro("system_time_raw", "0", true);
  ro("up_time", "0", true);
  ro("temperature_current", "35", true);
  ro("load_indication", "10", true);
  rw("scan_frequency", "20", true);
  rw("scan_direction", "ccw", false);
  rw("samples_per_scan", "1440", true);
  rw("ip_mode", "static", false);
  rw("ip_address", "127.0.0.1", false);
  rw("subnet_mask", "255.0.0.0", false);
  rw("gateway", "0.0.0.0", false);
  rw("operating_mode", "measure", false);
  rw("user_tag", "", false);
  rw("user_notes", "", false);
  return p;
}

// Samples per scan the fake accepts, and the highest frequency for each: an
// approximation of the R2000 HD table (1440 up to 50 Hz, 8400 @ 10, 4200 @ 20,
// 2800 @ 30 Hz; r2000-protocol.md section 1) as max = min(50, 84000 / samples).
bool ValidScanSetting(int samples, int hz) {
  static const int kSamples[] = {72,   90,   120,  144,  180,  240,  360,  400,  480,  600,
                                 720,  800,  900,  1200, 1440, 1680, 1800, 2100, 2400, 2520,
                                 2800, 3600, 4200, 5040, 5600, 6300, 7200, 8400};
  if (std::find(std::begin(kSamples), std::end(kSamples), samples) == std::end(kSamples)) return false;
  if (hz < 10 || hz > 50) return false;
  return hz <= std::min(50, 84000 / samples);
}

bool ParseInt(const std::string& s, long* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  *v = std::strtol(s.c_str(), &end, 10);
  return *end == '\0';
}

std::string JsonEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o.push_back('\\');
    if (static_cast<unsigned char>(c) < 0x20) continue;
    o.push_back(c);
  }
  return o;
}

struct Handle {
  std::string id;
  int serial = 0;
  bool tcp = true;
  PacketType type = PacketType::kC;
  long start_angle = -1800000;
  bool watchdog = true;
  long watchdog_timeout_ms = 60000;
  long max_points = 0;
  long skip_scans = 0;
  bool started = false;
  bool ignore_feeds = false;
  double last_feed = 0;
  // TCP
  Fd listen_fd;
  int data_port = 0;
  Fd client_fd;
  std::string out;          // bytes waiting to be sent
  std::string feed_buffer;  // bytes received from the client
  // UDP
  sockaddr_in udp_dest{};
  // Output state
  uint16_t scan_number = 0;
  uint64_t revolutions = 0;
  bool new_settings = false;
  bool skipped = false;      // packets skipped for a slow client: flag the next scan
};

}  // namespace

class FakeR2000::Impl {
 public:
  Impl(const FakeR2000Options& options, ScanSource source)
      : options_(options), source_(std::move(source)), rng_(options.seed), params_(DefaultParameters()) {}
  ~Impl() { Stop(); }

  Status Start();
  void Stop();
  int http_port() const { return http_port_; }
  FakeCounters counters() const {
    std::lock_guard<std::mutex> lock(mu_);
    FakeCounters c = counters_;
    c.handles_active = handles_.size();
    return c;
  }

 private:
  Status StartHttp(int port);
  void StopHttp();
  void Route(const httplib::Request& req, httplib::Response& res);
  // Command handlers fill `body` (fields after error_code/error_text) and return an error code.
  int Dispatch(const std::string& cmd, const httplib::Params& q, std::string* body, int* http_status);
  int GetParameter(const httplib::Params& q, std::string* body);
  int SetParameter(const httplib::Params& q);
  int RequestHandle(bool tcp, const httplib::Params& q, std::string* body);
  int ApplyHandleOptions(const httplib::Params& q, Handle* h);
  Handle* FindHandle(const httplib::Params& q, int* error);
  void DropHandle(const std::string& id);
  std::string Value(const std::string& name) const { return params_.at(name).value; }
  double Uniform() { return std::uniform_real_distribution<double>(0.0, 1.0)(rng_); }

  void StreamLoop();
  void ServiceSockets(double now);
  bool ReadyForScan(double now);
  void SendScan(const Scan& scan, double now);
  void EncodeScan(const Scan& scan, Handle* h, std::vector<std::vector<uint8_t>>* packets);
  void Emit(Handle* h, std::vector<uint8_t>& bytes, bool last_of_scan);
  void FlushTcp(Handle* h);

  FakeR2000Options options_;
  ScanSource source_;
  mutable std::mutex mu_;
  std::mt19937_64 rng_;
  std::map<std::string, Param> params_;
  std::map<std::string, std::unique_ptr<Handle>> handles_;
  int handle_serial_ = 0;
  bool http_error_used_ = false;
  FakeCounters counters_;
  Fd udp_fd_;

  std::unique_ptr<httplib::Server> server_;
  std::thread http_thread_;
  int http_port_ = 0;
  double start_mono_ = 0;

  std::thread stream_thread_;
  std::atomic<bool> stop_{false};
  bool running_ = false;
  // Streaming state (stream thread).
  Scan pending_;
  bool have_pending_ = false;
  bool source_done_ = false;
  double pace_origin_wall_ = 0;   // MonoNow() of the first scan sent
  double pace_origin_stamp_ = 0;  // its end time on the source clock
  double next_due_ = 0;
  double output_started_ = -1;    // first time a handle streamed (disconnect fault clock)
  double down_until_ = 0;
  bool disconnected_once_ = false;
  // disconnect_every: the source stamp of the first scan served since output
  // (re)started, and whether the period has run out (acted on next loop).
  double every_origin_stamp_ = 0;
  bool have_every_origin_ = false;
  bool every_due_ = false;
  bool clock_jumped_ = false;
  bool clock_restart_ = false;  // reboot: the next scan restarts the clock
  double stamp_offset_ = 0;     // s, added to the source's stamps (clock faults)
  uint64_t scans_produced_ = 0;
};

Status FakeR2000Options::Validate() const {
  if (http_port < 0 || http_port > 65535) return Status::InvalidInput("fake: --port must be in 0..65535");
  if (!(rate >= 0.0) || rate > 1000.0) return Status::InvalidInput("fake: --rate must be in [0, 1000] (0 = as fast as read)");
  if (max_handles < 1) return Status::InvalidInput("fake: max_handles must be >= 1");
  if (version_minor < 0) return Status::InvalidInput("fake: version_minor must be >= 0");
  return Status::Ok();
}

Status FakeR2000::Impl::StartHttp(int port) {
  auto server = std::make_unique<httplib::Server>();
  server->Get(R"(/cmd/([A-Za-z_]+))", [this](const httplib::Request& req, httplib::Response& res) { Route(req, res); });
  auto not_get = [](const httplib::Request&, httplib::Response& res) {
    res.status = 405;
    res.set_content("{\"error_code\":100,\"error_text\":\"method not allowed\"}", "application/json");
  };
  server->Post(R"(/cmd/.*)", not_get);
  server->Put(R"(/cmd/.*)", not_get);
  server->Delete(R"(/cmd/.*)", not_get);
  server->set_keep_alive_max_count(1);
  server->set_read_timeout(2, 0);
  server->set_write_timeout(2, 0);
  int bound = port;
  if (port == 0) {
    bound = server->bind_to_any_port("127.0.0.1");
    if (bound <= 0) return Status::Unavailable("fake: cannot bind 127.0.0.1");
  } else if (!server->bind_to_port("127.0.0.1", port)) {
    return Status::Unavailable("fake: cannot bind 127.0.0.1:" + std::to_string(port) + " (in use?)");
  }
  http_port_ = bound;
  server_ = std::move(server);
  http_thread_ = std::thread([s = server_.get()] { s->listen_after_bind(); });
  return Status::Ok();
}

void FakeR2000::Impl::StopHttp() {
  if (server_) server_->stop();
  if (http_thread_.joinable()) http_thread_.join();
  server_.reset();
}

Status FakeR2000::Impl::Start() {
  if (Status s = options_.Validate(); !s.ok()) return s;
  udp_fd_ = Fd(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0));
  if (!udp_fd_.valid()) return Status::IoError("fake: cannot create UDP socket");
  SetNonBlocking(udp_fd_.get());
  if (Status s = StartHttp(options_.http_port); !s.ok()) return s;
  start_mono_ = MonoNow();
  running_ = true;
  stop_ = false;
  stream_thread_ = std::thread([this] { StreamLoop(); });
  return Status::Ok();
}

void FakeR2000::Impl::Stop() {
  if (!running_) return;
  running_ = false;
  stop_ = true;
  if (stream_thread_.joinable()) stream_thread_.join();
  StopHttp();
  std::lock_guard<std::mutex> lock(mu_);
  handles_.clear();
}

void FakeR2000::Impl::Route(const httplib::Request& req, httplib::Response& res) {
  const std::string cmd = req.matches[1];
  std::string body;
  int http_status = 200;
  int code;
  {
    std::lock_guard<std::mutex> lock(mu_);
    ++counters_.http_requests;
    code = Dispatch(cmd, req.params, &body, &http_status);
  }
  std::string json = "{";
  if (!body.empty()) json += body + ",";
  json += "\"error_code\":" + std::to_string(code) + ",\"error_text\":\"" + PfsdpErrorText(code) + "\"}";
  res.status = http_status;
  res.set_content(json, "application/json");
}

int FakeR2000::Impl::Dispatch(const std::string& cmd, const httplib::Params& q, std::string* body,
                              int* http_status) {
  if (cmd == "get_protocol_info") {
    *body = "\"protocol_name\":\"pfsdp\",\"version_major\":1,\"version_minor\":" +
            std::to_string(options_.version_minor) +
            ",\"commands\":[\"get_protocol_info\",\"list_parameters\",\"get_parameter\",\"set_parameter\","
            "\"reset_parameter\",\"request_handle_udp\",\"request_handle_tcp\",\"get_scanoutput_config\","
            "\"set_scanoutput_config\",\"start_scanoutput\",\"stop_scanoutput\",\"feed_watchdog\","
            "\"release_handle\",\"reboot_device\",\"factory_reset\"]";
    return kPfsdpSuccess;
  }
  if (cmd == "list_parameters") {
    std::string list;
    for (const auto& [name, p] : params_) list += (list.empty() ? "\"" : ",\"") + name + "\"";
    *body = "\"parameters\":[" + list + "]";
    return kPfsdpSuccess;
  }
  if (cmd == "get_parameter") return GetParameter(q, body);
  if (cmd == "set_parameter") return SetParameter(q);
  if (cmd == "reset_parameter") {
    const auto defaults = DefaultParameters();
    auto it = q.find("list");
    if (it == q.end()) return kPfsdpArgumentMissing;
    std::stringstream in(it->second);
    std::string name;
    while (std::getline(in, name, ';')) {
      if (name.empty()) continue;
      auto p = params_.find(name);
      if (p == params_.end()) return kPfsdpUnknownParameter;
      if (p->second.read_only) return kPfsdpReadOnly;
      p->second = defaults.at(name);
    }
    return kPfsdpSuccess;
  }
  if (cmd == "request_handle_tcp" || cmd == "request_handle_udp") {
    return RequestHandle(cmd == "request_handle_tcp", q, body);
  }
  if (cmd == "get_scanoutput_config" || cmd == "set_scanoutput_config") {
    int err = 0;
    Handle* h = FindHandle(q, &err);
    if (h == nullptr) return err;
    if (cmd == "set_scanoutput_config") {
      if (int e = ApplyHandleOptions(q, h); e != 0) return e;
    }
    const char type[2] = {static_cast<char>(h->type), 0};
    *body = std::string("\"packet_type\":\"") + type + "\",\"start_angle\":" + std::to_string(h->start_angle) +
            ",\"watchdog\":\"" + (h->watchdog ? "on" : "off") +
            "\",\"watchdogtimeout\":" + std::to_string(h->watchdog_timeout_ms) +
            ",\"max_num_points_scan\":" + std::to_string(h->max_points) +
            ",\"skip_scans\":" + std::to_string(h->skip_scans);
    return kPfsdpSuccess;
  }
  if (cmd == "start_scanoutput" || cmd == "stop_scanoutput" || cmd == "feed_watchdog" ||
      cmd == "release_handle") {
    int err = 0;
    Handle* h = FindHandle(q, &err);
    if (h == nullptr) return err;
    if (cmd == "start_scanoutput") {
      h->started = true;
      h->last_feed = MonoNow();
    } else if (cmd == "stop_scanoutput") {
      h->started = false;
    } else if (cmd == "feed_watchdog") {
      ++counters_.feeds;
      if (!h->ignore_feeds) h->last_feed = MonoNow();
    } else {
      DropHandle(h->id);
      ++counters_.handles_released;
    }
    return kPfsdpSuccess;
  }
  if (cmd == "reboot_device") {
    handles_.clear();
    return kPfsdpSuccess;
  }
  if (cmd == "factory_reset") {
    handles_.clear();
    params_ = DefaultParameters();
    return kPfsdpSuccess;
  }
  *http_status = 404;
  return kPfsdpUnknownArgument;
}

int FakeR2000::Impl::GetParameter(const httplib::Params& q, std::string* body) {
  std::vector<std::string> names;
  auto it = q.find("list");
  if (it == q.end()) {
    for (const auto& [name, p] : params_) names.push_back(name);
  } else {
    std::stringstream in(it->second);
    std::string name;
    // A trailing ';' (sent by one driver) yields an empty name: skipped.
    while (std::getline(in, name, ';')) {
      if (!name.empty()) names.push_back(name);
    }
  }
  std::string out;
  for (const std::string& name : names) {
    auto p = params_.find(name);
    if (p == params_.end()) return kPfsdpUnknownParameter;
    if (!out.empty()) out += ",";
    out += "\"" + name + "\":" + (p->second.numeric ? p->second.value : "\"" + JsonEscape(p->second.value) + "\"");
  }
  *body = out;
  return kPfsdpSuccess;
}

int FakeR2000::Impl::SetParameter(const httplib::Params& q) {
  if (q.empty()) return kPfsdpArgumentMissing;
  std::map<std::string, Param> next = params_;
  for (const auto& [name, value] : q) {
    auto p = next.find(name);
    if (p == next.end()) return kPfsdpUnknownParameter;
    if (p->second.read_only) return kPfsdpReadOnly;
    if (name == "ip_mode" || name == "ip_address" || name == "subnet_mask" || name == "gateway") {
      return kPfsdpReadOnly;  // never let a test reconfigure the (fake) network
    }
    if (p->second.numeric) {
      long v = 0;
      if (!ParseInt(value, &v)) return kPfsdpInvalidValue;
    }
    if (name == "scan_direction" && value != "cw" && value != "ccw") return kPfsdpInvalidValue;
    if (name == "operating_mode" && value != "measure" && value != "emitter_off") return kPfsdpInvalidValue;
    p->second.value = value;
  }
  long hz = 0, samples = 0;
  ParseInt(next.at("scan_frequency").value, &hz);
  ParseInt(next.at("samples_per_scan").value, &samples);
  if (!ValidScanSetting(static_cast<int>(samples), static_cast<int>(hz))) return kPfsdpValueOutOfRange;
  const bool changed = next.at("scan_frequency").value != params_.at("scan_frequency").value ||
                       next.at("samples_per_scan").value != params_.at("samples_per_scan").value ||
                       next.at("scan_direction").value != params_.at("scan_direction").value;
  params_ = std::move(next);
  params_["scan_frequency_measured"].value = params_.at("scan_frequency").value;
  if (changed) {
    for (auto& [id, h] : handles_) h->new_settings = true;
  }
  return kPfsdpSuccess;
}

int FakeR2000::Impl::ApplyHandleOptions(const httplib::Params& q, Handle* h) {
  for (const auto& [key, value] : q) {
    long v = 0;
    if (key == "packet_type") {
      if (value != "A" && value != "B" && value != "C") return kPfsdpInvalidValue;
      h->type = static_cast<PacketType>(value[0]);
    } else if (key == "start_angle") {
      if (!ParseInt(value, &v)) return kPfsdpInvalidValue;
      if (v < -1800000 || v > 1800000) return kPfsdpValueOutOfRange;
      h->start_angle = v;
    } else if (key == "watchdog") {
      if (value != "on" && value != "off") return kPfsdpInvalidValue;
      h->watchdog = value == "on";
    } else if (key == "watchdogtimeout") {
      if (!ParseInt(value, &v)) return kPfsdpInvalidValue;
      if (v < 1 || v > 3600000) return kPfsdpValueOutOfRange;
      h->watchdog_timeout_ms = v;
    } else if (key == "max_num_points_scan") {
      if (!ParseInt(value, &v)) return kPfsdpInvalidValue;
      if (v < 0 || v > 65535) return kPfsdpValueOutOfRange;
      h->max_points = v;
    } else if (key == "skip_scans") {
      if (!ParseInt(value, &v)) return kPfsdpInvalidValue;
      if (v < 0 || v > 1000) return kPfsdpValueOutOfRange;
      h->skip_scans = v;
    } else if (key == "handle" || key == "address" || key == "port") {
      continue;
    } else {
      return kPfsdpUnknownArgument;
    }
  }
  return kPfsdpSuccess;
}

int FakeR2000::Impl::RequestHandle(bool tcp, const httplib::Params& q, std::string* body) {
  if (options_.faults.http_error != 0 && !http_error_used_) {
    http_error_used_ = true;
    return options_.faults.http_error;
  }
  if (static_cast<int>(handles_.size()) >= options_.max_handles) return kPfsdpResourceInUse;
  auto h = std::make_unique<Handle>();
  h->tcp = tcp;
  if (int e = ApplyHandleOptions(q, h.get()); e != 0) return e;
  if (tcp) {
    auto fd = ListenTcpLoopback(0, &h->data_port);
    if (!fd.ok()) return kPfsdpInternal;
    h->listen_fd = std::move(*fd);
  } else {
    auto a = q.find("address");
    auto p = q.find("port");
    if (a == q.end() || p == q.end()) return kPfsdpArgumentMissing;
    long port = 0;
    if (!ParseInt(p->second, &port) || port <= 0 || port > 65535) return kPfsdpInvalidValue;
    // Tests never touch a real network: loopback destinations only.
    if (!IsLoopbackAddress(a->second)) return kPfsdpInvalidValue;
    h->udp_dest.sin_family = AF_INET;
    h->udp_dest.sin_port = htons(static_cast<uint16_t>(port));
    inet_pton(AF_INET, a->second.c_str(), &h->udp_dest.sin_addr);
  }
  h->serial = ++handle_serial_;
  char id[32];
  std::snprintf(id, sizeof(id), "s%d%08llx", h->serial, static_cast<unsigned long long>(rng_() & 0xFFFFFFFFull));
  h->id = id;
  h->ignore_feeds = options_.faults.watchdog_expiry && h->serial == 1;
  h->scan_number = options_.faults.scan_number_wrap ? 65530 : 0;
  h->last_feed = MonoNow();
  *body = "\"handle\":\"" + h->id + "\"";
  if (tcp) *body += ",\"port\":" + std::to_string(h->data_port);
  ++counters_.handles_created;
  handles_[h->id] = std::move(h);
  return kPfsdpSuccess;
}

Handle* FakeR2000::Impl::FindHandle(const httplib::Params& q, int* error) {
  auto it = q.find("handle");
  if (it == q.end()) {
    *error = kPfsdpArgumentMissing;
    return nullptr;
  }
  auto h = handles_.find(it->second);
  if (h == handles_.end()) {
    *error = kPfsdpInvalidHandle;
    return nullptr;
  }
  return h->second.get();
}

void FakeR2000::Impl::DropHandle(const std::string& id) { handles_.erase(id); }

// --- data output ----------------------------------------------------------

void FakeR2000::Impl::ServiceSockets(double now) {
  std::vector<std::string> expired;
  for (auto& [id, hp] : handles_) {
    Handle* h = hp.get();
    if (h->tcp) {
      if (!h->client_fd.valid() && h->listen_fd.valid()) {
        const int c = ::accept4(h->listen_fd.get(), nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
        if (c >= 0) {
          h->client_fd = Fd(c);
          h->out.clear();
        }
      }
      if (h->client_fd.valid()) {
        char buf[256];
        const ssize_t n = ::recv(h->client_fd.get(), buf, sizeof(buf), MSG_DONTWAIT);
        if (n == 0) {
          h->client_fd.Close();
        } else if (n > 0) {
          h->feed_buffer.append(buf, static_cast<size_t>(n));
          size_t pos;
          while ((pos = h->feed_buffer.find(std::string(kFeedWatchdog, 8))) != std::string::npos) {
            if (options_.version_minor >= 1) {
              ++counters_.feeds;
              if (!h->ignore_feeds) h->last_feed = now;
            }
            h->feed_buffer.erase(0, pos + 8);
          }
          if (h->feed_buffer.size() > 64) h->feed_buffer.erase(0, h->feed_buffer.size() - 8);
        }
        FlushTcp(h);
      }
    }
    if (h->watchdog && now - h->last_feed > h->watchdog_timeout_ms / 1000.0) expired.push_back(id);
  }
  for (const std::string& id : expired) {
    DropHandle(id);
    ++counters_.handles_expired;
  }
}

void FakeR2000::Impl::FlushTcp(Handle* h) {
  while (!h->out.empty() && h->client_fd.valid()) {
    const ssize_t n = ::send(h->client_fd.get(), h->out.data(), h->out.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n > 0) {
      h->out.erase(0, static_cast<size_t>(n));
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) return;
    h->client_fd.Close();
    h->out.clear();
  }
}

bool FakeR2000::Impl::ReadyForScan(double now) {
  if (now < down_until_) return false;
  bool any = false;
  for (auto& [id, h] : handles_) {
    if (!h->started) continue;
    if (h->tcp && !h->client_fd.valid()) continue;
    any = true;
    if (options_.rate == 0.0 && h->tcp && h->out.size() > kFastModeBacklog) return false;
  }
  if (!any) return false;
  if (options_.rate == 0.0 || !have_pending_) return true;
  return now >= next_due_;
}

void FakeR2000::Impl::EncodeScan(const Scan& scan, Handle* h, std::vector<std::vector<uint8_t>>* packets) {
  long hz_param = 20, samples = 1440;
  ParseInt(Value("scan_frequency"), &hz_param);
  ParseInt(Value("samples_per_scan"), &samples);
  const double hz = options_.faults.scan_hz > 0 ? options_.faults.scan_hz : static_cast<double>(hz_param);
  const bool cw = Value("scan_direction") == "cw";
  const int32_t inc = static_cast<int32_t>((cw ? -3600000 : 3600000) / samples);
  const int total = h->max_points > 0 ? static_cast<int>(std::min<long>(h->max_points, samples)) : static_cast<int>(samples);
  const int header_size = options_.faults.header60 ? kMinHeaderSize : kLongHeaderSize;
  const int per_packet = static_cast<int>((kFullPacketBytes - header_size) / BytesPerPoint(h->type));
  const double dt = std::abs(inc) / 10000.0 / (360.0 * hz);
  // Map each output angle to the source beam nearest to it (the source may
  // have another resolution or start angle).
  const int m = scan.size();
  auto source_index = [&](int i) {
    const double angle = (h->start_angle + static_cast<double>(i) * inc) * kPi / 180.0 / 10000.0;
    if (m == 0 || scan.angle_increment == 0.0) return 0;
    long k = std::lround(NormalizeAngle(angle - scan.angle_min) / scan.angle_increment);
    k %= m;
    if (k < 0) k += m;
    return static_cast<int>(k);
  };
  const double t0 = scan.BeamTime(source_index(0));
  uint32_t flags = 0;
  if (h->new_settings) flags |= kFlagNewSettings;
  if (h->skipped) flags |= kFlagSkippedPackets;
  if (options_.faults.status_bits != 0 && scans_produced_ % 10 == 5) flags |= options_.faults.status_bits;
  h->new_settings = false;
  h->skipped = false;
  std::vector<PacketPoint> points;
  PacketHeader hd;
  hd.type = h->type;
  hd.header_size = static_cast<uint16_t>(header_size);
  hd.scan_number = h->scan_number;
  hd.status_flags = flags;
  hd.scan_frequency_mhz = static_cast<uint32_t>(std::lround(hz * 1000.0));
  hd.num_points_scan = static_cast<uint16_t>(total);
  hd.angular_increment = inc;
  uint16_t packet_number = 1;
  for (int first = 0; first < total; first += per_packet) {
    const int n = std::min(per_packet, total - first);
    points.resize(n);
    for (int k = 0; k < n; ++k) {
      const int src = source_index(first + k);
      const double r = src < m ? scan.ranges[src] : 0.0;
      PacketPoint& pt = points[k];
      pt.valid = Scan::IsReturn(r) && r < 1000.0;
      pt.distance_mm = pt.valid ? static_cast<uint32_t>(std::lround(r * 1000.0)) : 0;
      const double amp = src < m && src < static_cast<int>(scan.intensities.size()) ? scan.intensities[src] : 0.0;
      pt.amplitude = static_cast<uint16_t>(std::clamp(std::lround(amp), 0L, 4095L));
      if (pt.valid && pt.amplitude < kMinValidAmplitude && h->type != PacketType::kA) pt.amplitude = kMinValidAmplitude;
    }
    hd.packet_number = packet_number++;
    hd.first_index = static_cast<uint16_t>(first);
    hd.first_angle = static_cast<int32_t>(h->start_angle + static_cast<long>(first) * inc);
    hd.timestamp_raw = SecondsToNtp(t0 + stamp_offset_ + first * dt);
    packets->emplace_back();
    EncodePacket(hd, points.data(), points.size(), &packets->back());
  }
}

void FakeR2000::Impl::Emit(Handle* h, std::vector<uint8_t>& bytes, bool /*last_of_scan*/) {
  if (options_.faults.bad_magic > 0 && Uniform() < options_.faults.bad_magic) {
    bytes[0] = 0x00;
    bytes[1] = 0x00;
    ++counters_.packets_corrupted;
  }
  size_t length = bytes.size();
  bool close_after = false;
  if (options_.faults.truncate > 0 && Uniform() < options_.faults.truncate) {
    length = 10 + static_cast<size_t>(Uniform() * (bytes.size() - 11));
    ++counters_.packets_truncated;
    close_after = h->tcp;  // a TCP stream cut mid-packet: the connection goes away
  }
  std::string garbage;
  if (options_.faults.garbage > 0 && Uniform() < options_.faults.garbage) {
    const int n = 1 + static_cast<int>(Uniform() * 60);
    for (int i = 0; i < n; ++i) garbage.push_back(static_cast<char>(rng_() & 0xFF));
    ++counters_.garbage_runs;
  }
  if (h->tcp) {
    if (!h->client_fd.valid()) return;
    if (h->out.size() + garbage.size() + length > kTcpBufferLimit) {
      ++counters_.packets_overflowed;
      h->skipped = true;
      return;
    }
    h->out += garbage;
    h->out.append(reinterpret_cast<const char*>(bytes.data()), length);
    FlushTcp(h);
    if (close_after) {
      // Push what is queued (best effort), then cut the connection.
      h->client_fd.Close();
      h->out.clear();
    }
  } else {
    if (!garbage.empty()) {
      ::sendto(udp_fd_.get(), garbage.data(), garbage.size(), MSG_DONTWAIT,
               reinterpret_cast<const sockaddr*>(&h->udp_dest), sizeof(h->udp_dest));
    }
    const ssize_t n = ::sendto(udp_fd_.get(), bytes.data(), length, MSG_DONTWAIT,
                               reinterpret_cast<const sockaddr*>(&h->udp_dest), sizeof(h->udp_dest));
    if (n < 0) {
      ++counters_.packets_overflowed;
      h->skipped = true;
      return;
    }
  }
  ++counters_.packets_sent;
}

void FakeR2000::Impl::SendScan(const Scan& scan, double now) {
  if (clock_restart_) {
    clock_restart_ = false;
    stamp_offset_ = 1.0 - scan.stamp;
    // The scans go on from here at the scan rate, not in a burst that catches up.
    if (options_.rate > 0 && now > next_due_) pace_origin_wall_ += now - next_due_;
  }
  std::vector<std::vector<uint8_t>> packets;
  for (auto& [id, hp] : handles_) {
    Handle* h = hp.get();
    if (!h->started || (h->tcp && !h->client_fd.valid())) continue;
    const uint64_t rev = h->revolutions++;
    const bool skip = h->skip_scans > 0 && rev % static_cast<uint64_t>(h->skip_scans + 1) != 0;
    if (skip) {
      ++h->scan_number;
      continue;
    }
    packets.clear();
    EncodeScan(scan, h, &packets);
    ++h->scan_number;
    // Send order with the drop and reorder faults applied.
    std::vector<int> order;
    for (int i = 0; i < static_cast<int>(packets.size()); ++i) {
      if (options_.faults.drop > 0 && Uniform() < options_.faults.drop) {
        ++counters_.packets_dropped;
        continue;
      }
      order.push_back(i);
    }
    for (size_t i = 0; i + 1 < order.size(); ++i) {
      if (options_.faults.reorder > 0 && Uniform() < options_.faults.reorder) {
        std::swap(order[i], order[i + 1]);
        ++counters_.packets_reordered;
        ++i;
      }
    }
    for (size_t i = 0; i < order.size(); ++i) Emit(h, packets[order[i]], i + 1 == order.size());
    ++counters_.scans_sent;
  }
  (void)now;
}

void FakeR2000::Impl::StreamLoop() {
  while (!stop_) {
    const double now = MonoNow();
    bool restart_http = false, stop_http = false;
    {
      std::lock_guard<std::mutex> lock(mu_);
      const FakeFaults& f = options_.faults;
      const double k = f.time_scale;
      if (f.clock_jump_after_s > 0 && !clock_jumped_ && output_started_ >= 0 &&
          now - output_started_ >= f.clock_jump_after_s * k) {
        clock_jumped_ = true;
        stamp_offset_ += f.clock_jump_s;
      }
      if (f.disconnect_after_s > 0 && !disconnected_once_ && output_started_ >= 0 &&
          now - output_started_ >= f.disconnect_after_s * k) {
        // The scanner vanishes: every handle and connection is gone.
        disconnected_once_ = true;
        handles_.clear();
        down_until_ = now + f.disconnect_for_s * k;
        ++counters_.disconnects;
        stop_http = true;
      } else if (every_due_) {
        // Scan time ran out: the scanner goes away again, as one that reboots.
        every_due_ = false;
        have_every_origin_ = false;
        handles_.clear();
        down_until_ = now + f.disconnect_every_for_s;
        ++counters_.disconnects;
        stop_http = true;
      } else if (down_until_ > 0 && now >= down_until_ && !server_) {
        restart_http = true;
      }
    }
    if (stop_http) StopHttp();
    if (restart_http) {
      if (!StartHttp(http_port_).ok()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));  // port not free yet: retry
        continue;
      }
      std::lock_guard<std::mutex> lock(mu_);
      clock_restart_ = options_.faults.reboot;  // powered up again: a fresh clock
    }
    {
      std::lock_guard<std::mutex> lock(mu_);
      ServiceSockets(now);
      int produced = 0;
      // In fast mode several scans may go per loop; real time sends each when due.
      while (!source_done_ && !every_due_ && produced < 8 && ReadyForScan(MonoNow())) {
        if (!have_pending_) {
          const Status s = source_(&pending_);
          if (!s.ok()) {
            source_done_ = true;
            counters_.source_exhausted = true;
            break;
          }
          ++counters_.scans_read;
          have_pending_ = true;
          if (pace_origin_wall_ == 0) {
            pace_origin_wall_ = MonoNow();
            pace_origin_stamp_ = pending_.EndTime();
          }
          const double rate = options_.rate > 0 ? options_.rate : 1.0;
          if (options_.faults.scan_hz > 0) {
            next_due_ = pace_origin_wall_ + static_cast<double>(scans_produced_) / (options_.faults.scan_hz * rate);
          } else {
            next_due_ = pace_origin_wall_ + (pending_.EndTime() - pace_origin_stamp_) / rate;
          }
          if (options_.rate > 0 && MonoNow() < next_due_) break;
        }
        if (output_started_ < 0) output_started_ = MonoNow();
        SendScan(pending_, MonoNow());
        ++scans_produced_;
        if (options_.faults.disconnect_every_s > 0) {
          // On the source's clock (before the clock faults' offset): the
          // scanner time that has been served, whatever the wall time.
          if (!have_every_origin_) {
            have_every_origin_ = true;
            every_origin_stamp_ = pending_.stamp;
          } else if (pending_.stamp - every_origin_stamp_ >= options_.faults.disconnect_every_s) {
            every_due_ = true;
          }
        }
        have_pending_ = false;
        ++produced;
      }
    }
    std::this_thread::sleep_for(std::chrono::microseconds(options_.rate == 0.0 ? 200 : 1000));
  }
}

// --- public face ---------------------------------------------------------

FakeR2000::FakeR2000(const FakeR2000Options& options, ScanSource source)
    : impl_(std::make_unique<Impl>(options, std::move(source))) {}
FakeR2000::~FakeR2000() { impl_->Stop(); }
Status FakeR2000::Start() { return impl_->Start(); }
void FakeR2000::Stop() { impl_->Stop(); }
int FakeR2000::http_port() const { return impl_->http_port(); }
FakeCounters FakeR2000::counters() const { return impl_->counters(); }

}  // namespace reflo::live
