// reflo soak: days of driving in minutes (issue 14, section 3, the replay part).
//
// One lap of the soak_eight scenario (a figure of eight through the warehouse
// hall that ends where it starts, at speed) is simulated once with noise-free
// ranges. It is then driven again and again, each lap with fresh range noise
// and the stamps running on, through the localizer and the SORLA CAN encoder
// (frames to a sink that counts and discards them), until --soak_scans scans.
//
// Every 100,000 scans a row: resident memory, CPU per scan, and the error
// figures of those scans; per simulated hour (72,000 scans at 20 Hz) the mean
// error. Acceptance, checked at the end (exit 1 when one fails):
//  - resident memory grows by at most 1 MB after the first row (the warm-up);
//  - false confidence (status 1-3 more than 0.10 m or 1 deg off) stays 0;
//  - the drive never loses lock (no status 4/5 after the first fix);
//  - the first and the last hour's mean errors differ by at most 0.2 mm.
#include <gflags/gflags.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "command.h"
#include "common_flags.h"
#include "reflo/can/can_output.h"
#include "reflo/core/localizer.h"
#include "reflo/sim/scan_simulator.h"
#include "reflo/sim/scenario.h"

DEFINE_int64(soak_scans, 5184000, "soak: scans to drive (5,184,000: 72 h at 20 Hz)");
DEFINE_bool(soak_odometry, false, "soak: feed the lap's simulated wheel odometry to the localizer");
DEFINE_string(soak_out, "", "soak: CSV of the rows (every 100,000 scans) to write");

namespace reflo::cli {
namespace {

constexpr const char* kName = "soak";
constexpr int64_t kRowScans = 100000;
constexpr int64_t kHourScans = 72000;  // 1 h at 20 Hz
constexpr double kMaxRssGrowthBytes = 1 << 20;
constexpr double kMaxHourDrift = 0.0002;  // m, first vs last hour mean error

// Counts the frames and forgets them: a sink that never grows.
class DiscardSink : public can::CanSink {
 public:
  can::SendResult Send(const can::CanFrame&, double) override { return Count(can::SendResult::kSent); }
  const std::string& name() const override { return name_; }

 private:
  const std::string name_ = "discard";
};

// Fresh range noise per lap without drawing 1440 normals per scan: a table
// of normals indexed by a xorshift stream.
class NoiseTable {
 public:
  explicit NoiseTable(uint64_t seed) : state_(seed | 1) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    for (double& v : table_) v = n(rng);
  }
  double Next() {
    state_ ^= state_ << 13;
    state_ ^= state_ >> 7;
    state_ ^= state_ << 17;
    return table_[state_ & (kSize - 1)];
  }

 private:
  static constexpr size_t kSize = 1 << 16;
  std::vector<double> table_ = std::vector<double>(kSize);
  uint64_t state_;
};

double ResidentBytes() {
  std::ifstream statm("/proc/self/statm");
  long size = 0, resident = 0;
  statm >> size >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE));
}

double CpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct Block {
  int64_t scans = 0, localized = 0, false_confidence = 0, lost = 0;
  double sum_error = 0.0, max_error = 0.0;
  double mean() const { return localized ? sum_error / localized : 0.0; }
};

int RunSoak() {
  if (FLAGS_soak_scans < 1) return UsageError(kName, "--soak_scans must be >= 1");
  if (FLAGS_seed < 0) return UsageError(kName, "--seed must be >= 0");
  sim::ScenarioParams params;
  params.seed = static_cast<uint64_t>(FLAGS_seed);
  StatusOr<sim::Scenario> scenario = sim::MakeScenario("soak_eight", params);
  if (!scenario.ok()) return Fail(kName, scenario.status());
  const double range_sigma = scenario->scanner.range_sigma;
  scenario->scanner.range_sigma = 0.0;  // added per lap below

  // The lap, once.
  const auto t_sim = std::chrono::steady_clock::now();
  std::vector<Scan> lap;
  std::vector<PoseRecord> truth;
  {
    sim::ScanSimulator simulator(*scenario, params.seed);
    Scan scan;
    PoseRecord record;
    while (simulator.Next(&scan, &record)) {
      lap.push_back(scan);
      truth.push_back(record);
    }
  }
  if (lap.empty()) return Fail(kName, Status::Internal("the soak lap has no scans"));
  const double lap_s = scenario->trajectory->end_time() - scenario->trajectory->start_time();
  const std::vector<OdomSample> odom =
      FLAGS_soak_odometry ? sim::SimulateOdometry(*scenario, 0.0, params.seed) : std::vector<OdomSample>();
  const double sim_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_sim).count();
  std::printf("reflo soak: lap of %zu scans (%.2f s, simulated in %.1f s), %lld scans to drive, %s\n", lap.size(),
              lap_s, sim_s, static_cast<long long>(FLAGS_soak_scans),
              FLAGS_soak_odometry ? "with odometry" : "LiDAR only");

  auto loc = Localizer::Create({}, scenario->map, scenario->init_map ? &*scenario->init_map : nullptr,
                               scenario->nominal_mount.T_vehicle_lidar);
  if (!loc.ok()) return Fail(kName, loc.status());
  can::CanOutputOptions can_options;
  can_options.input.enabled = false;
  std::vector<std::unique_ptr<can::CanSink>> sinks;
  sinks.push_back(std::make_unique<DiscardSink>());
  auto can_output = can::CanOutput::CreateWithSinks(can_options, std::move(sinks));
  if (!can_output.ok()) return Fail(kName, can_output.status());

  std::FILE* csv = nullptr;
  if (!FLAGS_soak_out.empty()) {
    csv = std::fopen(FLAGS_soak_out.c_str(), "w");
    if (!csv) return Fail(kName, Status::IoError("cannot write " + FLAGS_soak_out));
    std::fprintf(csv, "scans,sim_hours,rss_mb,cpu_us_per_scan,mean_error_mm,max_error_mm,localized,"
                      "false_confidence,lost\n");
  }
  std::printf("| scans | simulated h | RSS (MB) | CPU per scan (us) | mean / max error (mm) | localized | "
              "false confidence | status 4/5 |\n|---|---|---|---|---|---|---|---|\n");

  NoiseTable noise(params.seed * 7919 + 13);
  Scan work = lap.front();
  Block row, hour, total;
  std::vector<double> hour_means;
  bool locked = false;
  double rss_warm = 0.0, rss_max_after = 0.0, cpu_row = CpuSeconds();
  size_t next_odom = 0;
  int64_t lap_index = 0;
  for (int64_t n = 0; n < FLAGS_soak_scans; ++n) {
    const size_t i = static_cast<size_t>(n % static_cast<int64_t>(lap.size()));
    if (i == 0 && n > 0) {
      ++lap_index;
      next_odom = 0;
    }
    const double shift = lap_s * static_cast<double>(lap_index);
    const Scan& src = lap[i];
    work.stamp = src.stamp + shift;
    for (size_t k = 0; k < src.ranges.size(); ++k) {
      work.ranges[k] = src.ranges[k] > 0.0 ? src.ranges[k] + range_sigma * noise.Next() : src.ranges[k];
      work.intensities[k] = src.intensities[k];
    }
    while (next_odom < odom.size() && odom[next_odom].stamp + shift <= work.EndTime()) {
      OdomSample sample = odom[next_odom++];
      sample.stamp += shift;
      (*loc)->AddOdometry(sample);
    }
    const LocalizationResult& r = (*loc)->Process(work);
    (*can_output)->Publish(r);

    const bool ok = IsLocalized(r.status);
    locked = locked || ok;
    for (Block* b : {&row, &hour, &total}) {
      ++b->scans;
      if (locked && (r.status == NavStatus::kMismatch || r.status == NavStatus::kFailure)) ++b->lost;
    }
    if (ok) {
      const Pose2& t = truth[i].T_map_vehicle;
      const double e = (r.T_map_vehicle.translation() - t.translation()).norm();
      const double h = std::abs(NormalizeAngle(r.T_map_vehicle.theta - t.theta));
      for (Block* b : {&row, &hour, &total}) {
        ++b->localized;
        b->sum_error += e;
        b->max_error = std::max(b->max_error, e);
        if (e > 0.10 || h > DegToRad(1.0)) ++b->false_confidence;
      }
    }
    if (hour.scans == kHourScans) {
      hour_means.push_back(hour.mean());
      hour = Block();
    }
    if (row.scans == kRowScans || n + 1 == FLAGS_soak_scans) {
      const double rss = ResidentBytes(), cpu = CpuSeconds();
      if (total.scans == row.scans) {
        rss_warm = rss;
      } else {
        rss_max_after = std::max(rss_max_after, rss);
      }
      const double us = 1e6 * (cpu - cpu_row) / static_cast<double>(row.scans);
      cpu_row = cpu;
      const double hours = static_cast<double>(n + 1) / kHourScans;
      std::printf("| %lld | %.2f | %.1f | %.1f | %.2f / %.1f | %.1f %% | %lld | %lld |\n",
                  static_cast<long long>(n + 1), hours, rss / 1e6, us, 1e3 * row.mean(), 1e3 * row.max_error,
                  100.0 * row.localized / row.scans, static_cast<long long>(row.false_confidence),
                  static_cast<long long>(row.lost));
      std::fflush(stdout);  // a row as it comes, also into a file or a pipe
      if (csv) {
        std::fprintf(csv, "%lld,%.4f,%.3f,%.2f,%.4f,%.3f,%lld,%lld,%lld\n", static_cast<long long>(n + 1), hours,
                     rss / 1e6, us, 1e3 * row.mean(), 1e3 * row.max_error, static_cast<long long>(row.localized),
                     static_cast<long long>(row.false_confidence), static_cast<long long>(row.lost));
        std::fflush(csv);
      }
      row = Block();
    }
  }
  if (csv) std::fclose(csv);
  (void)(*can_output)->Close();

  // The acceptance.
  const double growth = rss_max_after > 0.0 ? rss_max_after - rss_warm : 0.0;
  const bool memory_ok = growth <= kMaxRssGrowthBytes;
  const bool confidence_ok = total.false_confidence == 0;
  const bool lock_ok = total.lost == 0;
  const double drift = hour_means.size() >= 2 ? std::abs(hour_means.back() - hour_means.front()) : 0.0;
  const bool drift_ok = drift <= kMaxHourDrift;
  std::printf("\nreflo soak: %lld scans (%.1f simulated h, %lld laps), %s; CAN: %s\n",
              static_cast<long long>(total.scans), static_cast<double>(total.scans) / kHourScans,
              static_cast<long long>(lap_index + 1), FLAGS_soak_odometry ? "with odometry" : "LiDAR only",
              (*can_output)->Summary().c_str());
  std::printf("  resident memory after the warm-up: +%.0f kB (limit 1024 kB): %s\n", growth / 1e3,
              memory_ok ? "ok" : "FAILED");
  std::printf("  false confidence: %lld: %s\n", static_cast<long long>(total.false_confidence),
              confidence_ok ? "ok" : "FAILED");
  std::printf("  status 4/5 after the first fix: %lld: %s\n", static_cast<long long>(total.lost),
              lock_ok ? "ok" : "FAILED");
  if (hour_means.size() >= 2) {
    std::printf("  mean error, first / last hour: %.3f / %.3f mm (limit 0.2 mm apart): %s\n",
                1e3 * hour_means.front(), 1e3 * hour_means.back(), drift_ok ? "ok" : "FAILED");
  } else {
    std::printf("  mean error, first / last hour: fewer than 2 simulated hours, not judged\n");
  }
  std::printf("  mean / max error over the drive: %.2f / %.1f mm, %.2f %% localized\n", 1e3 * total.mean(),
              1e3 * total.max_error, 100.0 * total.localized / total.scans);
  return memory_ok && confidence_ok && lock_ok && drift_ok ? 0 : 1;
}

}  // namespace

REFLO_COMMAND(soak, "days of simulated driving in minutes: memory, CPU, lock and error over the run",
              {"soak_scans", "soak_odometry", "soak_out", "seed"}, RunSoak);

}  // namespace reflo::cli
