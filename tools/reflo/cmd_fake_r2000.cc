// reflo fake-r2000: a protocol-faithful fake Pepperl+Fuchs R2000 on
// 127.0.0.1 for tests and for trying `reflo run` without hardware
// (r2000-protocol.md section 7). Scans come from a scan log (--scans) or the
// simulator (--scenario); --rate is the real-time factor (0: as fast as the
// client reads); --faults injects seeded, deterministic faults; --loop plays
// the source again and again (loop_source.h) for runs longer than it.
//
// Prints "fake-r2000: listening on 127.0.0.1:PORT" on stdout once serving
// (useful with --port=0), and a counter summary on exit.
#include <csignal>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include <gflags/gflags.h>

#include "command.h"
#include "common_flags.h"
#include "reflo/io/scan_log.h"
#include "reflo/live/fake_r2000.h"
#include "reflo/live/loop_source.h"
#include "reflo/sim/scan_simulator.h"
#include "reflo/sim/scenario.h"

DECLARE_string(scenario);
DECLARE_double(duration_s);
DEFINE_int32(port, 8080, "fake-r2000: HTTP port on 127.0.0.1 (0: ephemeral, printed on stdout)");
DEFINE_double(rate, 1.0, "fake-r2000: real-time factor (2 = twice as fast; 0 = as fast as the client reads)");
DEFINE_string(faults, "",
              "fake-r2000: comma-separated faults: drop:P, reorder:P, bad_magic:P, garbage:P, truncate:P, "
              "header60, watchdog_expiry, disconnect_after:S[:DOWN_S] (once, S s of wall time after the output "
              "started; away DOWN_S s, default 2), disconnect_every:S[:DOWN_S] (every S s of scanner time, the "
              "stamps of the scans served; away DOWN_S s of wall time, default 2), scan_hz:HZ, status_bits:MASK, "
              "wrap, http_error:CODE, reboot, clock_jump:S:JUMP_S, time_scale:K");
DEFINE_bool(loop, false,
            "fake-r2000: at the end of --scans/--scenario start it again, the stamps running on (shifted by one "
            "pass's span plus one scan period); the scenario's scans repeat exactly (same seed)");

namespace reflo::cli {
namespace {

constexpr const char* kName = "fake-r2000";
volatile std::sig_atomic_t g_fake_stop = 0;
extern "C" void OnFakeSignal(int) { g_fake_stop = 1; }

int RunFake() {
  if (FLAGS_scans.empty() == FLAGS_scenario.empty()) {
    return UsageError(kName, "give exactly one of --scans=LOG and --scenario=NAME");
  }
  StatusOr<live::FakeFaults> faults = live::ParseFaults(FLAGS_faults);
  if (!faults.ok()) return UsageError(kName, "--faults: " + faults.status().message());
  if (!std::isfinite(FLAGS_duration_s) || FLAGS_duration_s < 0) {
    return UsageError(kName, "--duration_s must be >= 0 (0: until SIGINT/SIGTERM)");
  }
  if (FLAGS_seed < 0) return UsageError(kName, "--seed must be >= 0");
  live::FakeR2000Options options;
  options.http_port = FLAGS_port;
  options.rate = FLAGS_rate;
  options.seed = static_cast<uint64_t>(FLAGS_seed);
  options.faults = *faults;
  if (Status s = options.Validate(); !s.ok()) return UsageError(kName, s.message());

  // The source from its first scan: opened once, and again at each wrap with --loop.
  live::ScanSourceOpener open;
  if (!FLAGS_scans.empty()) {
    StatusOr<ScanFormat> format = ParseScanFormat(FLAGS_format);
    if (!format.ok()) return UsageError(kName, "--format: " + format.status().message());
    ScanReaderOptions ro;
    ro.format = *format;
    ro.scan_rate_hz = FLAGS_scan_rate_hz;
    open = [path = FLAGS_scans, ro]() -> StatusOr<live::ScanSource> {
      auto r = ScanReader::Open(path, ro);
      if (!r.ok()) return r.status();
      std::shared_ptr<ScanReader> reader(std::move(*r));
      return live::ScanSource([reader](Scan* scan) { return reader->Next(scan); });
    };
  } else {
    sim::ScenarioParams params;
    params.seed = static_cast<uint64_t>(FLAGS_seed);
    auto s = sim::MakeScenario(FLAGS_scenario, params);
    if (!s.ok()) return Fail(kName, s.status());
    // Built once (the simulator only reads it); a simulator per pass.
    auto scenario = std::make_shared<sim::Scenario>(std::move(*s));
    open = [scenario, seed = params.seed]() -> StatusOr<live::ScanSource> {
      auto simulator = std::make_shared<sim::ScanSimulator>(*scenario, seed);
      return live::ScanSource([scenario, simulator](Scan* scan) {
        PoseRecord truth;
        return simulator->Next(scan, &truth) ? Status::Ok() : Status::EndOfData();
      });
    };
  }
  // Opened here also with --loop (which opens its own): a bad log fails before serving.
  StatusOr<live::ScanSource> first = open();
  if (!first.ok()) return Fail(kName, first.status());
  live::ScanSource source = std::move(*first);
  std::shared_ptr<live::LoopingSource> looping;
  if (FLAGS_loop) {
    looping = std::make_shared<live::LoopingSource>(open);
    source = [looping](Scan* scan) { return looping->Next(scan); };
  }

  live::FakeR2000 fake(options, source);
  if (Status s = fake.Start(); !s.ok()) return Fail(kName, s);
  std::printf("fake-r2000: listening on 127.0.0.1:%d\n", fake.http_port());
  std::fflush(stdout);

  struct sigaction sa {};
  sa.sa_handler = OnFakeSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  const auto t0 = std::chrono::steady_clock::now();
  while (!g_fake_stop) {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (FLAGS_duration_s > 0 && elapsed >= FLAGS_duration_s) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  fake.Stop();
  const live::FakeCounters c = fake.counters();
  std::fprintf(stderr,
               "fake-r2000: %llu http requests, %llu scans read, %llu scans sent, %llu packets sent; faults: "
               "dropped %llu reordered %llu bad-magic %llu garbage %llu truncated %llu overflowed %llu; handles: "
               "created %llu released %llu expired %llu; feeds %llu; disconnects %llu%s%s\n",
               static_cast<unsigned long long>(c.http_requests), static_cast<unsigned long long>(c.scans_read),
               static_cast<unsigned long long>(c.scans_sent), static_cast<unsigned long long>(c.packets_sent),
               static_cast<unsigned long long>(c.packets_dropped), static_cast<unsigned long long>(c.packets_reordered),
               static_cast<unsigned long long>(c.packets_corrupted), static_cast<unsigned long long>(c.garbage_runs),
               static_cast<unsigned long long>(c.packets_truncated), static_cast<unsigned long long>(c.packets_overflowed),
               static_cast<unsigned long long>(c.handles_created), static_cast<unsigned long long>(c.handles_released),
               static_cast<unsigned long long>(c.handles_expired), static_cast<unsigned long long>(c.feeds),
               static_cast<unsigned long long>(c.disconnects), c.source_exhausted ? "; source exhausted" : "",
               looping ? ("; laps " + std::to_string(looping->laps())).c_str() : "");
  return 0;
}

}  // namespace

static CommandRegistrar fake_r2000_registrar(
    "fake-r2000", "a fake R2000 scanner on 127.0.0.1 (HTTP + scan data) for tests and demos",
    {"port", "scans", "scenario", "format", "scan_rate_hz", "rate", "faults", "loop", "seed", "duration_s"}, RunFake);

}  // namespace reflo::cli
