// reflo run: live on the vehicle, R2000 scanner -> localizer -> CAN bus
// (interfaces.md section 1).
//
// Threads: receive (this thread: the driver's Poll loop, watchdog fed by the
// driver's own timer thread), localize and send (LivePipeline). Every
// --stats_period_s a line reports the latency median (last packet -> CAN
// frames handed to the sinks), the drop counters and the count of each reason
// (reason_counts.h) of the scans delivered so far.
//
// Pose CSV (--poses_out): stamp,x,y,theta,status,rms,matched (section 6) on
// the scanner clock, then the extra columns
//   host_stamp  host wall-clock time (s since the epoch) of the same instant
//   partial     1 when packets of the scan were missing (their beams: no return)
//   fate        0 processed, 1 dropped (overload, newest scan won),
//               2 dropped (status flags), 3 device defect (status 5)
//   detected    reflectors extracted from the scan
// and last `reason` (section 9). Rows of unprocessed scans carry the
// prediction with status 4 (or the track's own status when it was not
// localized) and reason invalid_scan (live_pipeline.h).
//
// --poses_out, --record and --can_log are written as rotating segments by the
// recorder's own thread (recorder.h, segment_writer.h); the send thread only
// copies into its bounded queues. SIGHUP closes the open segments (new ones
// follow) and reloads --map, --init_map and --mount: a localizer is built on
// them first and swapped in between two scans; if that fails, the old one
// stays, with an error line. systemd: sd_notifier.h.
#include <csignal>
#include <cmath>
#include <cstdio>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <gflags/gflags.h>
#include <glog/logging.h>

#include "command.h"
#include "common_flags.h"
#include "localization_inputs.h"
#include "reason_counts.h"
#include "reflo/can/can_output.h"
#include "reflo/can/input_applier.h"
#include "reflo/can/socketcan_sink.h"
#include "reflo/core/localizer.h"
#include "reflo/io/map_io.h"
#include "reflo/io/mount_io.h"
#include "reflo/live/live_pipeline.h"
#include "reflo/live/net.h"
#include "reflo/live/r2000_driver.h"
#include "reflo/live/recorder.h"
#include "reflo/live/sd_notifier.h"
#include "reflo/live/state_file.h"
#include "reflo/monitor/live_monitor.h"
#include "run_monitor.h"

DECLARE_double(duration_s);
DECLARE_int32(max_scans);
DEFINE_string(scanner, "", "run: R2000 command interface HOST[:HTTP_PORT] (port default 80)");
DEFINE_string(transport, "tcp", "run: scan data stream, tcp|udp");
DEFINE_string(can, "", "run: SocketCAN interface to send the SORLA frames on (e.g. can0)");
DEFINE_string(record, "", "run: record the raw scans in the native scan log (for reflo refine)");
DEFINE_string(state_file, "",
              "run: last good pose, saved once a second and used as a warm start "
              "(default: <poses_out>.state when --poses_out is given; 'none' disables)");
DEFINE_double(stats_period_s, 10.0, "run: seconds between the latency / drop-counter lines");
DEFINE_double(segment_s, 600.0, "run: seconds after which a recording segment is closed and a new one started");
DEFINE_double(segment_mb, 0.0, "run: MB (1e6 bytes) at which a recording segment is closed (0: no size limit)");
DEFINE_double(keep_gb, 0.0, "run: GB (1e9 bytes) of closed segments kept per output, oldest deleted first (0: all)");
DEFINE_int32(watchdog_timeout_ms, 10000, "run: scanner watchdog timeout, ms (fed every max(1 s, timeout/4))");

namespace reflo::cli {
namespace {

constexpr const char* kName = "run";
volatile std::sig_atomic_t g_stop = 0;
volatile std::sig_atomic_t g_hup = 0;
extern "C" void OnSignal(int) { g_stop = 1; }
extern "C" void OnHangup(int) { g_hup = 1; }

bool ParseScanner(const std::string& text, std::string* host, int* port) {
  *port = 80;
  const auto colon = text.rfind(':');
  *host = text.substr(0, colon);
  if (colon != std::string::npos) {
    const std::string p = text.substr(colon + 1);
    if (p.empty() || p.size() > 5 || p.find_first_not_of("0123456789") != std::string::npos) return false;
    *port = std::stoi(p);
    if (*port < 1 || *port > 65535) return false;
  }
  return !host->empty() && host->find_first_of(" /") == std::string::npos;
}

// The CAN input counters, copied under the CAN lock for the stats lines.
struct CanInputStats {
  bool enabled = false;
  can::InputCounters frames;  // decoded: accepted / ignored (unknown ID, wrong DLC, out of range)
  can::InputApplyCounts applied;
};

class RunSinks : public live::PipelineSinks {
 public:
  RunSinks() {
    for (const std::string& name : PoseExtraColumns()) row_.extra.emplace_back(name, 0.0);
  }
  static std::vector<std::string> PoseExtraColumns() { return {"host_stamp", "partial", "fate", "detected"}; }

  can::CanOutput* can = nullptr;
  live::Recorder* recorder = nullptr;
  live::SdNotifier* notifier = nullptr;
  monitor::LiveMonitor* monitor = nullptr;
  std::string state_path;

  void Processed(double mono_now) override { notifier->Alive(mono_now); }
  void ClockJump(double jump_s, double raw_stamp, uint64_t count) override {
    char line[200];
    std::snprintf(line, sizeof(line),
                  "run: scanner clock jumped by %+.3f s (at scanner time %.6f); taken out, the output stamps go "
                  "on continuously (jump %llu)",
                  jump_s, raw_stamp, static_cast<unsigned long long>(count));
    LOG(WARNING) << line;
  }
  void Resumed(const Pose2& T_map_vehicle, double silent_s) override {
    LOG(INFO) << "run: scans again after " << silent_s << " s: resuming at rest from the last pose x "
              << T_map_vehicle.x << " y " << T_map_vehicle.y << " theta " << T_map_vehicle.theta;
  }

  // Localize thread. The socket is shared with PublishCan (send thread), which
  // may close and re-open it: one lock around both; Publish never blocks, so
  // the wait is at most one publish.
  void ApplyInput(Localizer* localizer, double stamp) override {
    if (monitor != nullptr) monitor->ApplyControl(localizer, stamp);
    if (can == nullptr || !can->input_enabled()) return;
    can::InputApplyCounts n;
    {
      std::lock_guard<std::mutex> l(can_mu_);
      n = input_.PollAndApply(can, stamp, localizer);
    }
    // Logged outside the lock; only the first of each, a controller may send them often.
    if (n.set_pose + n.reinitialize + n.held == 0) return;
    char when[64];
    std::snprintf(when, sizeof(when), "scanner time %.3f s", stamp);
    if (n.set_pose > 0 && !logged_set_pose_) {
      logged_set_pose_ = true;
      LOG(INFO) << "run: CAN set-pose applied (" << when << "); later ones are counted";
    }
    if (n.reinitialize > 0 && !logged_reinit_) {
      logged_reinit_ = true;
      LOG(INFO) << "run: CAN re-initialization request applied (" << when << "); later ones are counted";
    }
    if (n.held > 0 && !logged_held_) {
      logged_held_ = true;
      LOG(INFO) << "run: CAN set-pose / re-initialization before the first scan: applied at the first scan";
    }
  }
  void Observe(const Scan& scan, const LocalizationResult& r) override {
    if (monitor != nullptr) monitor->Publish(scan, r);
  }
  can::CanOutputCounters OutputCounters() {
    if (can == nullptr) return {};
    std::lock_guard<std::mutex> l(can_mu_);
    return can->counters();
  }
  void PublishCan(const LocalizationResult& r) override {
    if (can == nullptr) return;
    std::lock_guard<std::mutex> l(can_mu_);
    can->Publish(r);
  }
  CanInputStats InputStats() {
    CanInputStats st;
    if (can == nullptr || !can->input_enabled()) return st;
    std::lock_guard<std::mutex> l(can_mu_);
    st.enabled = true;
    st.frames = can->input_counters();
    st.applied = input_.totals();
    return st;
  }
  // Send thread: copies into the recorder's queues, no allocation once they have grown.
  void Log(const live::ScanOutcome& o) override {
    if (recorder->has_poses()) {
      row_.stamp = o.end_stamp;
      row_.T_map_vehicle = o.result.T_map_vehicle;
      row_.status = o.result.status;
      row_.rms = o.result.rms;
      row_.matched = o.result.matched;
      row_.reason = o.result.reason;
      row_.extra[0].second = o.host_stamp;
      row_.extra[1].second = o.partial ? 1.0 : 0.0;
      row_.extra[2].second = static_cast<double>(o.fate);
      row_.extra[3].second = static_cast<double>(o.result.detected);
      recorder->PushPose(row_);
    }
    if (recorder->has_scans() && !o.scan.scan.ranges.empty()) recorder->PushScan(o.scan.scan);
  }
  void SaveState(const LocalizationResult& r) override {
    last_good_ = r;
    have_good_ = true;
    SaveNow();
  }
  void SaveNow() {
    if (state_path.empty() || !have_good_) return;
    live::SavedState st{last_good_.stamp, last_good_.T_map_vehicle, last_good_.status};
    if (Status s = live::SaveState(state_path, st); !s.ok() && state_errors_++ == 0) LOG(ERROR) << s.message();
  }

 private:
  std::mutex can_mu_;  // CanOutput's socket: Publish (send thread) vs input reads (localize thread)
  can::InputApplier input_;
  bool logged_set_pose_ = false, logged_reinit_ = false, logged_held_ = false;  // localize thread only
  PoseRecord row_;  // its extra columns named once, their values set per row
  LocalizationResult last_good_;
  bool have_good_ = false;
  uint64_t state_errors_ = 0;
};

// "" when input frames are off, else "; can input: accepted ... ignored ...".
std::string InputStatsText(const CanInputStats& st) {
  if (!st.enabled) return "";
  char buf[384];
  std::snprintf(buf, sizeof(buf),
                "; can input: accepted %llu (applied set-pose %llu, re-init %llu, odometry %llu; "
                "odometry dropped before the first scan %llu, held for the first scan %llu) ignored %llu "
                "(unknown ID %llu, wrong DLC %llu, out of range %llu)",
                static_cast<unsigned long long>(st.frames.accepted),
                static_cast<unsigned long long>(st.applied.set_pose),
                static_cast<unsigned long long>(st.applied.reinitialize),
                static_cast<unsigned long long>(st.applied.odometry),
                static_cast<unsigned long long>(st.applied.odometry_no_clock),
                static_cast<unsigned long long>(st.applied.held),
                static_cast<unsigned long long>(st.frames.ignored()),
                static_cast<unsigned long long>(st.frames.unknown_id),
                static_cast<unsigned long long>(st.frames.wrong_dlc),
                static_cast<unsigned long long>(st.frames.out_of_range));
  return buf;
}

std::string StatsLine(const live::PipelineCounters& p, const live::LatencySummary& l,
                      const live::DriverCounters& d, live::LinkState link) {
  char buf[1536];  // room for every counter and every reason at 20 digits
  std::snprintf(buf, sizeof(buf),
                "latency median %.3f ms p99 %.3f ms max %.3f ms (%zu scans); delivered %llu processed %llu "
                "localized %llu partial %llu; dropped: overload %llu flags %llu defect %llu send-queue %llu "
                "can-superseded %llu; stale publishes %llu; link %s, handshakes %llu, silences %llu, "
                "disconnects %llu, malformed %llu, resyncs %llu, missing packets %llu, out-of-order %llu, "
                "watchdog feeds %llu (failed %llu), clock jumps %llu, resumed from the last pose %llu; %s",
                l.median_s * 1e3, l.p99_s * 1e3, l.max_s * 1e3, l.count,
                static_cast<unsigned long long>(p.delivered), static_cast<unsigned long long>(p.processed),
                static_cast<unsigned long long>(p.localized), static_cast<unsigned long long>(p.partial),
                static_cast<unsigned long long>(p.dropped_overload), static_cast<unsigned long long>(p.dropped_flags),
                static_cast<unsigned long long>(p.defect), static_cast<unsigned long long>(p.send_queue_dropped),
                static_cast<unsigned long long>(p.can_skipped), static_cast<unsigned long long>(p.stale_publishes),
                live::LinkStateName(link), static_cast<unsigned long long>(d.handshakes),
                static_cast<unsigned long long>(d.silences), static_cast<unsigned long long>(d.disconnects),
                static_cast<unsigned long long>(d.stream.malformed + d.udp_malformed),
                static_cast<unsigned long long>(d.stream.resyncs),
                static_cast<unsigned long long>(d.assembler.missing_packets),
                static_cast<unsigned long long>(d.assembler.out_of_order),
                static_cast<unsigned long long>(d.watchdog_feeds),
                static_cast<unsigned long long>(d.watchdog_feed_failures),
                static_cast<unsigned long long>(p.clock_jumps), static_cast<unsigned long long>(p.resumed),
                ReasonCountsText(p.reasons).c_str());
  return buf;
}

int RunRun() {
  // --- command line -----------------------------------------------------
  std::string host;
  int http_port = 80;
  if (FLAGS_scanner.empty()) return UsageError(kName, "--scanner=HOST[:HTTP_PORT] is required");
  if (!ParseScanner(FLAGS_scanner, &host, &http_port)) {
    return UsageError(kName, "--scanner='" + FLAGS_scanner + "' is not HOST[:HTTP_PORT] with a port in 1..65535");
  }
  StatusOr<live::Transport> transport = live::ParseTransport(FLAGS_transport);
  if (!transport.ok()) return UsageError(kName, "--transport: " + transport.status().message());
  if (FLAGS_map.empty()) return UsageError(kName, "--map=FILE is required");
  if (!std::isfinite(FLAGS_duration_s) || FLAGS_duration_s < 0) {
    return UsageError(kName, "--duration_s must be a number >= 0 (0: until SIGINT/SIGTERM)");
  }
  if (FLAGS_max_scans < 0) return UsageError(kName, "--max_scans must be >= 0 (0: no limit)");
  if (!std::isfinite(FLAGS_stats_period_s) || FLAGS_stats_period_s <= 0) {
    return UsageError(kName, "--stats_period_s must be a number > 0");
  }
  std::string state_path = FLAGS_state_file;
  if (state_path.empty() && !FLAGS_poses_out.empty()) state_path = FLAGS_poses_out + ".state";
  if (state_path == "none") state_path.clear();
  live::RecorderOptions recorder_options;
  recorder_options.poses_path = FLAGS_poses_out;
  recorder_options.pose_extra_columns = RunSinks::PoseExtraColumns();
  recorder_options.record_path = FLAGS_record;
  recorder_options.can_log_path = FLAGS_can_log;
  recorder_options.segments.segment_s = FLAGS_segment_s;
  recorder_options.segments.segment_mb = FLAGS_segment_mb;
  recorder_options.segments.keep_gb = FLAGS_keep_gb;
  if (Status s = recorder_options.Validate(); !s.ok()) return UsageError(kName, "--" + s.message());

  // --- inputs -----------------------------------------------------------
  LocalizationInputs inputs;
  if (Status s = LoadConfigFlag(&inputs.config); !s.ok()) return Fail(kName, s);
  if (inputs.config.can.input.enabled && FLAGS_can.empty()) {
    return UsageError(kName, FLAGS_config + ": can_input.enabled needs --can=IFACE to read the input frames from");
  }
  recorder_options.can_iface_name = inputs.config.can.candump_iface;
  if (Status s = LoadMapsAndMount(&inputs); !s.ok()) return Fail(kName, s);
  StatusOr<std::unique_ptr<Localizer>> localizer =
      Localizer::Create(inputs.config.localizer, inputs.map, inputs.init_map.get(), inputs.mount.T_vehicle_lidar);
  if (!localizer.ok()) return Fail(kName, localizer.status());
  std::unique_ptr<monitor::LiveMonitor> live_monitor;
  if (RunMonitorWanted()) {
    StatusOr<std::unique_ptr<monitor::LiveMonitor>> m = StartRunMonitor(inputs);
    if (!m.ok()) return Fail(kName, m.status());
    live_monitor = std::move(*m);
  }
  std::optional<Pose2> warm_start;
  if (!state_path.empty()) {
    StatusOr<live::SavedState> st = live::LoadState(state_path);
    if (st.ok() && IsLocalized(st->status)) {
      warm_start = st->T_map_vehicle;
      LOG(INFO) << "warm start from " << state_path << ": x " << st->T_map_vehicle.x << " y "
                << st->T_map_vehicle.y << " theta " << st->T_map_vehicle.theta;
    } else if (!st.ok() && st.status().code() != StatusCode::kNotFound) {
      LOG(WARNING) << st.status().message() << " (ignored: initializing from scratch)";
    }
  }

  // --- recordings (before the scanner: a bad name fails before its handle is taken) ---
  auto log_error = [](const std::string& line) { LOG(ERROR) << line; };
  auto log_info = [](const std::string& line) { LOG(INFO) << line; };
  StatusOr<std::unique_ptr<live::Recorder>> recorder =
      live::Recorder::Create(recorder_options, log_error, log_info);
  if (!recorder.ok()) return Fail(kName, recorder.status());

  // --- scanner ----------------------------------------------------------
  live::SdNotifier notifier;
  live::LivePipeline* pipeline_ptr = nullptr;
  bool streaming = false;
  // --max_scans: a count, not a time, so that a soak against a fake at full
  // speed ends at the same scan however fast it runs. Exactly N: the scans of
  // the last read past the count are not submitted.
  uint64_t submitted = 0;
  bool count_reached = false;
  live::R2000DriverOptions driver_options;
  driver_options.host = host;
  driver_options.http_port = http_port;
  driver_options.transport = *transport;
  driver_options.watchdog_timeout_ms = FLAGS_watchdog_timeout_ms;
  if (Status s = driver_options.Validate(); !s.ok()) return UsageError(kName, s.message());
  auto log_fn = [](live::LogLevel level, const std::string& msg) {
    if (level == live::LogLevel::kInfo) {
      LOG(INFO) << msg;
    } else if (level == live::LogLevel::kWarning) {
      LOG(WARNING) << msg;
    } else {
      LOG(ERROR) << msg;
    }
  };
  StatusOr<std::unique_ptr<live::R2000Driver>> driver = live::R2000Driver::Connect(
      driver_options, log_fn, [&](live::AssembledScan&& s) {
        if (pipeline_ptr == nullptr) return;
        if (!streaming) {
          streaming = true;
          notifier.Ready();  // the first scan, before the localizer's first ping
        }
        if (count_reached) return;
        pipeline_ptr->Submit(std::move(s));
        count_reached = FLAGS_max_scans > 0 && ++submitted >= static_cast<uint64_t>(FLAGS_max_scans);
      });
  if (!driver.ok()) return Fail(kName, driver.status());

  // --- CAN (after the scanner: the CAN settings byte needs its rate) ------
  std::unique_ptr<can::CanOutput> can_output;
  can::CanOutputOptions can_options = inputs.config.can;  // frame options from --config
  // Input frames without --can is refused by CreateWithSinks() (exit 2), never ignored.
  if (!FLAGS_can.empty() || !FLAGS_can_log.empty() || can_options.input.enabled) {
    can_options.candump_path.clear();  // the recorder writes --can_log, as segments
    can_options.socketcan_iface = FLAGS_can;
    const double hz = (*driver)->info().scan_frequency_hz;
    if (hz > 0) can_options.sorla.scan_rate_hz = hz;
    if (Status s = can_options.Validate(); !s.ok()) return Fail(kName, s);
    std::vector<std::unique_ptr<can::CanSink>> can_sinks;
    if (!FLAGS_can.empty()) {
      can::SocketCanOptions o;
      o.iface = FLAGS_can;
      o.initial_backoff_s = can_options.socketcan_initial_backoff_s;
      o.max_backoff_s = can_options.socketcan_max_backoff_s;
      StatusOr<std::unique_ptr<can::SocketCanSink>> sink = can::SocketCanSink::Open(o);
      if (!sink.ok()) return Fail(kName, sink.status());  // the driver releases its handle on destruction
      can_sinks.push_back(std::move(sink).value());
    }
    if (!FLAGS_can_log.empty()) {
      can_sinks.push_back(std::make_unique<live::RecorderCanSink>(recorder->get(), "candump:" + FLAGS_can_log));
    }
    StatusOr<std::unique_ptr<can::CanOutput>> created =
        can::CanOutput::CreateWithSinks(can_options, std::move(can_sinks));
    if (!created.ok()) return Fail(kName, created.status());
    can_output = std::move(created).value();
  }

  RunSinks sinks;
  sinks.can = can_output.get();
  sinks.recorder = recorder->get();
  sinks.notifier = &notifier;
  sinks.state_path = state_path;
  sinks.monitor = live_monitor.get();
  live::PipelineOptions pipeline_options;
  if ((*driver)->info().scan_frequency_hz > 0) pipeline_options.default_scan_hz = (*driver)->info().scan_frequency_hz;
  std::vector<std::unique_ptr<Localizer>> localizers;  // the one in use, and any being swapped in
  localizers.push_back(std::move(*localizer));
  (*recorder)->Start();
  live::LivePipeline pipeline(pipeline_options, localizers.back().get(), &sinks, warm_start);
  pipeline.Start();
  pipeline_ptr = &pipeline;

  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  sa.sa_handler = OnHangup;
  sigaction(SIGHUP, &sa, nullptr);
  // A file-size limit must fail the write (EFBIG: the recording stops), not kill the vehicle's localizer.
  std::signal(SIGXFSZ, SIG_IGN);

  // SIGHUP: the map files again; the old localizer stays unless the new one is built.
  auto reload = [&]() {
    LocalizationInputs fresh;
    fresh.config = inputs.config;
    Status s = LoadMapsAndMount(&fresh);
    StatusOr<std::unique_ptr<Localizer>> next =
        s.ok() ? Localizer::Create(fresh.config.localizer, fresh.map, fresh.init_map.get(), fresh.mount.T_vehicle_lidar)
               : StatusOr<std::unique_ptr<Localizer>>(s);
    if (!next.ok()) {
      LOG(ERROR) << "run: SIGHUP: map not reloaded, the old one stays in use: " << next.status().message();
      return;
    }
    localizers.push_back(std::move(*next));
    pipeline.ReplaceLocalizer(localizers.back().get());
    LOG(INFO) << "run: SIGHUP: " << FLAGS_map << " reloaded (" << fresh.map.reflectors.size()
              << " reflectors), in use from the next scan";
  };
  auto delete_retired = [&]() {
    for (Localizer* old : pipeline.TakeRetired()) {
      for (auto it = localizers.begin(); it != localizers.end(); ++it) {
        if (it->get() == old) {
          localizers.erase(it);
          break;
        }
      }
    }
  };

  // --- receive loop -----------------------------------------------------
  const double t0 = live::MonoNow();
  double next_stats = t0 + FLAGS_stats_period_s;
  double next_monitor = t0;
  live::LatencySummary monitor_latency;  // the last stats period's: TakeLatency is the stats line's
  while (!g_stop) {
    const double now = live::MonoNow();
    if (FLAGS_duration_s > 0 && now - t0 >= FLAGS_duration_s) break;
    if (count_reached) break;
    (*driver)->Poll(0.05);
    if (g_hup) {
      g_hup = 0;
      (*recorder)->RequestRotate();
      reload();
    }
    delete_retired();
    if (live_monitor && live::MonoNow() >= next_monitor) {
      next_monitor = live::MonoNow() + 1.0;
      live_monitor->SetCounters(RunMonitorCounters(pipeline.counters(), monitor_latency,
                                                   sinks.OutputCounters(), sinks.InputStats().applied));
    }
    if (live::MonoNow() >= next_stats) {
      next_stats += FLAGS_stats_period_s;
      const live::LatencySummary process = pipeline.TakeProcessTime();
      char localize[96];
      std::snprintf(localize, sizeof(localize), "; localizer step median %.3f ms max %.3f ms",
                    process.median_s * 1e3, process.max_s * 1e3);
      monitor_latency = pipeline.TakeLatency();
      LOG(INFO) << "run: "
                << StatsLine(pipeline.counters(), monitor_latency, (*driver)->counters(), (*driver)->state())
                << localize << InputStatsText(sinks.InputStats()) << "; " << (*recorder)->Summary();
    }
  }

  // --- shutdown: stop output, release the handle, close the segments ------
  notifier.Stopping();
  (*driver)->Close();
  if (live_monitor) live_monitor->Stop();
  pipeline_ptr = nullptr;
  pipeline.Stop();
  sinks.SaveNow();
  int exit_code = 0;
  if (can_output) {
    const Status s = can_output->Close();
    LOG(INFO) << "run: " << can_output->Summary();
    if (!s.ok()) exit_code = Fail(kName, s);
  }
  (*recorder)->Stop();
  const live::PipelineCounters c = pipeline.counters();
  std::fprintf(stderr, "reflo run: %s%s%s; %s; map reloads %llu; %s\n", g_stop ? "stopped by signal, " : "",
               StatsLine(c, pipeline.PeekLatency(), (*driver)->counters(), (*driver)->state()).c_str(),
               InputStatsText(sinks.InputStats()).c_str(), (*recorder)->Summary().c_str(),
               static_cast<unsigned long long>(pipeline.localizer_swaps()), "handle released");
  // A recording that stopped on a full disk is reported, but localization went on: not a failed run.
  return exit_code;
}

}  // namespace

static CommandRegistrar run_registrar(
    "run", "live: R2000 scanner -> localizer -> CAN bus",
    {"scanner", "transport", "map", "init_map", "mount", "config", "can", "can_log", "poses_out", "record",
     "duration_s", "max_scans", "state_file", "stats_period_s", "watchdog_timeout_ms", "segment_s", "segment_mb", "keep_gb",
     "monitor", "monitor_control"},
    RunRun);

}  // namespace reflo::cli
