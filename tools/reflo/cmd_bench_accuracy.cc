// reflo bench-accuracy: runs the simulator's paper scenarios in memory through
// the localizer and prints a Markdown table with the paper's figures beside
// reflo's (circle-fit centres, the default; and the paper's Gaussian centre).
//
// Definitions (errors are of the VEHICLE pose against the simulator's truth at
// the scan's last beam):
//  - init rows: the first fix of each of the 9 static positions.
//  - speed / turn / displacement rows: every scan after the first fix;
//    mean / max over the localized ones (status 1-3); "fail" counts scans after
//    the first fix that were not localized.
//  - recovery: lost episodes (status 5) that ended in a new fix.
//  - false confidence: localized scans whose position error exceeds 0.10 m or
//    heading error 1 deg.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gflags/gflags.h>

#include "command.h"
#include "common_flags.h"
#include "reflo/config/localizer_config.h"
#include "reflo/core/localizer.h"
#include "reflo/sim/scan_simulator.h"
#include "reflo/sim/scenario.h"

namespace reflo::cli {
namespace {

constexpr const char* kName = "bench-accuracy";
constexpr double kFalseConfidencePos = 0.10;              // m
constexpr double kFalseConfidenceHeading = 0.0174532925;  // rad (1 deg)

struct RunStats {
  int scans = 0;
  int after_lock = 0;
  int localized = 0;
  int failures = 0;  // after the first fix, not localized
  double sum_pos = 0, max_pos = 0, sum_head = 0, max_head = 0;
  int false_confidence = 0;
  int lost_episodes = 0;
  int relocalized = 0;
  bool locked = false;
  Pose2 first_error;  // truth^-1-free: (dx, dy, dtheta) of the first fix, map frame
  double mean_pos() const { return localized ? sum_pos / localized : NAN; }
  double mean_head() const { return localized ? sum_head / localized : NAN; }
};

StatusOr<RunStats> Run(const std::string& name, const sim::ScenarioParams& params, const LocalizerOptions& options,
                       int max_scans = 0) {
  StatusOr<sim::Scenario> scenario = sim::MakeScenario(name, params);
  if (!scenario.ok()) return scenario.status();
  const sim::Scenario& s = *scenario;
  StatusOr<std::unique_ptr<Localizer>> loc = Localizer::Create(
      options, s.map, s.init_map ? &*s.init_map : nullptr, s.nominal_mount.T_vehicle_lidar);
  if (!loc.ok()) return loc.status();
  sim::ScanSimulator simulator(s, params.seed);
  Scan scan;
  PoseRecord truth;
  RunStats st;
  bool lost = false;
  while (simulator.Next(&scan, &truth)) {
    const LocalizationResult& r = (*loc)->Process(scan);
    ++st.scans;
    const bool ok = IsLocalized(r.status);
    if (r.status == NavStatus::kFailure && !lost) {
      lost = true;
      ++st.lost_episodes;
    }
    if (ok && lost) {
      lost = false;
      ++st.relocalized;
    }
    const double dx = r.T_map_vehicle.x - truth.T_map_vehicle.x;
    const double dy = r.T_map_vehicle.y - truth.T_map_vehicle.y;
    const double dth = NormalizeAngle(r.T_map_vehicle.theta - truth.T_map_vehicle.theta);
    if (ok && !st.locked) {
      st.locked = true;
      st.first_error = Pose2(dx, dy, dth);
    }
    if (st.locked) {
      ++st.after_lock;
      if (!ok) ++st.failures;
    }
    if (ok) {
      const double pos = std::hypot(dx, dy), head = std::abs(dth);
      ++st.localized;
      st.sum_pos += pos;
      st.sum_head += head;
      st.max_pos = std::max(st.max_pos, pos);
      st.max_head = std::max(st.max_head, head);
      if (pos > kFalseConfidencePos || head > kFalseConfidenceHeading) ++st.false_confidence;
    }
    if (max_scans > 0 && st.scans >= max_scans) break;
  }
  return st;
}

std::string Num(double v, int digits) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

struct InitStats {
  double x_mean = 0, x_max = 0, y_mean = 0, y_max = 0, h_mean = 0, h_max = 0;
  int locked = 0;
};

StatusOr<InitStats> RunInit(int n, const LocalizerOptions& options, int seed) {
  InitStats out;
  for (int pos = 0; pos < 9; ++pos) {
    sim::ScenarioParams p;
    p.seed = seed + pos;
    p.position = pos;
    p.duration_s = 0.5;
    StatusOr<RunStats> st = Run("init_" + std::to_string(n), p, options, 10);
    if (!st.ok()) return st.status();
    if (!st->locked) continue;
    ++out.locked;
    const double x = std::abs(st->first_error.x) * 1e3, y = std::abs(st->first_error.y) * 1e3;
    const double h = RadToDeg(std::abs(st->first_error.theta));
    out.x_mean += x;
    out.y_mean += y;
    out.h_mean += h;
    out.x_max = std::max(out.x_max, x);
    out.y_max = std::max(out.y_max, y);
    out.h_max = std::max(out.h_max, h);
  }
  if (out.locked) {
    out.x_mean /= out.locked;
    out.y_mean /= out.locked;
    out.h_mean /= out.locked;
  }
  return out;
}

std::string Track(const RunStats& s) {
  return Num(s.mean_pos() * 1e3, 2) + " / " + Num(s.max_pos * 1e3, 1) + " mm, " + Num(RadToDeg(s.mean_head()), 3) +
         " deg, fail " + std::to_string(s.failures) + "/" + std::to_string(s.after_lock);
}

int RunBenchAccuracy() {
  LocalizerOptions circle;
  if (!FLAGS_config.empty()) {
    StatusOr<LocalizerOptions> loaded = LoadLocalizerConfig(FLAGS_config, circle);
    if (!loaded.ok()) return Fail(kName, loaded.status());
    circle = *loaded;
  }
  circle.extraction.centre_method = CentreMethod::kCircleFit;
  LocalizerOptions gaussian = circle;
  gaussian.extraction.centre_method = CentreMethod::kGaussian;
  const int seed = FLAGS_seed;
  const auto t0 = std::chrono::steady_clock::now();

  std::printf("| experiment | metric | paper | reflo (circle fit) | reflo (Gaussian centre) |\n");
  std::printf("|---|---|---|---|---|\n");
  struct PaperInit {
    int n;
    const char *x, *y, *h;
  };
  const PaperInit paper_init[] = {{3, "9.05 / 18.4", "3.52 / 5.3", "0.64 / 1.07"},
                                  {4, "7.64 / 15.7", "4.12 / 8.1", "0.48 / 1.07"},
                                  {5, "7.89 / 13.4", "3.36 / 6.0", "0.62 / 1.29"}};
  for (const PaperInit& pi : paper_init) {
    StatusOr<InitStats> a = RunInit(pi.n, circle, seed);
    StatusOr<InitStats> b = RunInit(pi.n, gaussian, seed);
    if (!a.ok()) return Fail(kName, a.status());
    if (!b.ok()) return Fail(kName, b.status());
    const std::string name = "init, " + std::to_string(pi.n) + " reflectors (9 positions)";
    std::printf("| %s | X mean / max (mm) | %s | %s / %s | %s / %s |\n", name.c_str(), pi.x, Num(a->x_mean, 2).c_str(),
                Num(a->x_max, 2).c_str(), Num(b->x_mean, 2).c_str(), Num(b->x_max, 2).c_str());
    std::printf("| | Y mean / max (mm) | %s | %s / %s | %s / %s |\n", pi.y, Num(a->y_mean, 2).c_str(),
                Num(a->y_max, 2).c_str(), Num(b->y_mean, 2).c_str(), Num(b->y_max, 2).c_str());
    std::printf("| | heading mean / max (deg) | %s | %s / %s | %s / %s |\n", pi.h, Num(a->h_mean, 3).c_str(),
                Num(a->h_max, 3).c_str(), Num(b->h_mean, 3).c_str(), Num(b->h_max, 3).c_str());
    std::printf("| | positions locked | 9 | %d / 9 | %d / 9 |\n", a->locked, b->locked);
  }
  struct Row {
    const char* scenario;
    const char* label;
    const char* paper;
  };
  const Row rows[] = {
      {"corridor_0.4", "corridor 0.4 m/s", "6.45 / 22"},      {"corridor_0.7", "corridor 0.7 m/s", "(Fig. 10)"},
      {"corridor_1.4", "corridor 1.4 m/s", "(Fig. 10)"},      {"corridor_2.8", "corridor 2.8 m/s", "(Fig. 10)"},
      {"corridor_4.2", "corridor 4.2 m/s", "9.87 mean"},      {"turn_2.6", "turn 2.6 m/s, 1.4 rad/s", "(Sec. 3.3)"},
      {"displaced_0", "displaced 0 mm", "6.45 / 22"},         {"displaced_10", "displaced 10 mm", "8.82 / 26"},
      {"displaced_20", "displaced 20 mm", "8.84 / 26"},       {"displaced_30", "displaced 30 mm", "12.17 / 35"},
  };
  sim::ScenarioParams params;
  params.seed = seed;
  for (const Row& row : rows) {
    StatusOr<RunStats> a = Run(row.scenario, params, circle);
    StatusOr<RunStats> b = Run(row.scenario, params, gaussian);
    if (!a.ok()) return Fail(kName, a.status());
    if (!b.ok()) return Fail(kName, b.status());
    std::printf("| %s | pos. mean / max, heading mean, failures | %s mm | %s | %s |\n", row.label, row.paper,
                Track(*a).c_str(), Track(*b).c_str());
  }
  {
    LocalizerOptions off = circle, off_g = gaussian;
    off.motion.deskew = DeskewMode::kOff;
    off_g.motion.deskew = DeskewMode::kOff;
    StatusOr<RunStats> a = Run("turn_2.6", params, off);
    StatusOr<RunStats> b = Run("turn_2.6", params, off_g);
    if (!a.ok()) return Fail(kName, a.status());
    if (!b.ok()) return Fail(kName, b.status());
    std::printf("| turn 2.6 m/s, motion compensation OFF | pos. mean / max, heading mean, failures | - | %s | %s |\n",
                Track(*a).c_str(), Track(*b).c_str());
  }
  {
    StatusOr<RunStats> a = Run("recovery", params, circle);
    StatusOr<RunStats> b = Run("recovery", params, gaussian);
    if (!a.ok()) return Fail(kName, a.status());
    if (!b.ok()) return Fail(kName, b.status());
    std::printf("| recovery (10 drives out of view) | lost episodes re-localized; false confidence | 10 of 10 | %d of %d; "
                "%d | %d of %d; %d |\n",
                a->relocalized, a->lost_episodes, a->false_confidence, b->relocalized, b->lost_episodes,
                b->false_confidence);
  }
  for (const char* name : {"clutter", "warehouse"}) {
    StatusOr<RunStats> a = Run(name, params, circle);
    StatusOr<RunStats> b = Run(name, params, gaussian);
    if (!a.ok()) return Fail(kName, a.status());
    if (!b.ok()) return Fail(kName, b.status());
    std::printf("| %s | false confidence; localized share; pos. mean / max | 0 (target) | %d; %.1f %%; %s / %s mm | "
                "%d; %.1f %%; %s / %s mm |\n",
                name, a->false_confidence, 100.0 * a->localized / std::max(1, a->scans),
                Num(a->mean_pos() * 1e3, 2).c_str(), Num(a->max_pos * 1e3, 1).c_str(), b->false_confidence,
                100.0 * b->localized / std::max(1, b->scans), Num(b->mean_pos() * 1e3, 2).c_str(),
                Num(b->max_pos * 1e3, 1).c_str());
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::fprintf(stderr, "reflo bench-accuracy: seed %d, %.1f s\n", seed, seconds);
  return 0;
}

}  // namespace

static CommandRegistrar bench_accuracy_registrar("bench-accuracy",
                                                 "simulated paper scenarios -> accuracy table beside the paper's",
                                                 {"seed", "config"}, RunBenchAccuracy);

}  // namespace reflo::cli
