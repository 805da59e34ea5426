// reflo bench-accuracy: runs the simulator's scenarios in memory through the
// localizer and prints two Markdown tables: the paper's figures beside
// reflo's (circle-fit centres and the paper's Gaussian centre, LiDAR only),
// then the tracking of every moving scenario LiDAR-only and with wheel
// odometry (Gaussian centre, the default), for one seed or several.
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
//  - status 4/5: scans after the first fix with status 4 or 5.
//  - in view: the truth's matched count, mapped reflectors hit by at least
//    one beam; "localized with >= 3 in view" is the share of the scans after
//    the first fix with 3 or more in view that are localized.
//  - lock after blind: for every blind stretch (scans with fewer than 3 in
//    view for at least kMinBlind seconds, starting after the first fix), the
//    time from the first scan with 3 or more in view again to the first
//    localized scan. An episode not localized before the next blind stretch
//    or the end of the run is not regained.
//  - worst of several seeds: per column the worst value any seed gave (the
//    largest count, error and lock time, the smallest share, the seed that
//    regained the smallest share of its episodes).
//  - main reasons: the two most frequent FailReasons of the status 4/5 scans
//    after the first fix ("unset": the localizer gave none).
// With odometry, the localizer gets sim::SimulateOdometry's samples up to each
// scan's end time before the scan, as `reflo localize --odom` does.
#include <gflags/gflags.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "command.h"
#include "common_flags.h"
#include "reflo/config/localizer_config.h"
#include "reflo/core/localizer.h"
#include "reflo/sim/scan_simulator.h"
#include "reflo/sim/scenario.h"

DEFINE_string(seeds, "",
              "bench-accuracy: seeds N[,N...] for the tracking table, worst of them beside the first "
              "(default: --seed); the paper table uses the first");
DEFINE_string(only, "",
              "bench-accuracy: run only these rows, scenario names NAME[,NAME...] (init_3, corridor_1.4, "
              "turn_ramps, ...)");

namespace reflo::cli {
namespace {

constexpr const char* kName = "bench-accuracy";
constexpr double kFalseConfidencePos = 0.10;              // m
constexpr double kFalseConfidenceHeading = 0.0174532925;  // rad (1 deg)
constexpr double kMinBlind = 0.5;  // s: shorter dips below 3 in view are no blind stretch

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
  int status45 = 0;   // after the first fix
  int in_view = 0;    // after the first fix, truth.matched >= 3
  int in_view_localized = 0;
  int blind_episodes = 0;             // blind stretches after the first fix, followed by 3+ in view
  std::vector<double> lock_times;     // s, of the regained episodes
  std::map<FailReason, int> reasons;  // of the status 4/5 scans after the first fix
  double mean_pos() const { return localized ? sum_pos / localized : NAN; }
  double mean_head() const { return localized ? sum_head / localized : NAN; }
  double in_view_share() const { return in_view ? static_cast<double>(in_view_localized) / in_view : NAN; }
};

// One localizer fed by the shared simulation.
struct Variant {
  LocalizerOptions options;
  bool odometry = false;
};

// The bookkeeping of one variant's run, scan by scan.
class Tracker {
 public:
  void Add(const PoseRecord& truth, const LocalizationResult& r);
  RunStats Finish() { return st_; }

 private:
  RunStats st_;
  bool lost_ = false;
  double blind_since_ = NAN;  // stamp of the first scan of the current blind stretch
  double view_since_ = NAN;   // stamp of the first scan in view again (an open episode)
};

void Tracker::Add(const PoseRecord& truth, const LocalizationResult& r) {
  RunStats& st = st_;
  ++st.scans;
  const bool ok = IsLocalized(r.status);
  if (r.status == NavStatus::kFailure && !lost_) {
    lost_ = true;
    ++st.lost_episodes;
  }
  if (ok && lost_) {
    lost_ = false;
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
    if (r.status == NavStatus::kMismatch || r.status == NavStatus::kFailure) {
      ++st.status45;
      ++st.reasons[r.reason];
    }
    const bool in_view = truth.matched >= 3;
    if (in_view) {
      ++st.in_view;
      st.in_view_localized += ok;
    }
    // Blind stretches and the lock time after them.
    if (!in_view) {
      if (std::isnan(blind_since_)) blind_since_ = truth.stamp;
    } else {
      if (!std::isnan(blind_since_) && truth.stamp - blind_since_ >= kMinBlind) {
        ++st.blind_episodes;  // an open episode not regained by now stays unregained
        view_since_ = truth.stamp;
      }
      blind_since_ = NAN;
    }
    if (ok && !std::isnan(view_since_)) {
      st.lock_times.push_back(truth.stamp - view_since_);
      view_since_ = NAN;
    }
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
}

// Simulates the scenario once and feeds every scan to one localizer per variant.
StatusOr<std::vector<RunStats>> RunVariants(const std::string& name, const sim::ScenarioParams& params,
                                            const std::vector<Variant>& variants, int max_scans = 0) {
  StatusOr<sim::Scenario> scenario = sim::MakeScenario(name, params);
  if (!scenario.ok()) return scenario.status();
  const sim::Scenario& s = *scenario;
  std::vector<std::unique_ptr<Localizer>> localizers;
  for (const Variant& v : variants) {
    StatusOr<std::unique_ptr<Localizer>> loc = Localizer::Create(
        v.options, s.map, s.init_map ? &*s.init_map : nullptr, s.nominal_mount.T_vehicle_lidar);
    if (!loc.ok()) return loc.status();
    localizers.push_back(std::move(loc).value());
  }
  const std::vector<OdomSample> odometry = sim::SimulateOdometry(s, 0.0, params.seed);
  std::vector<size_t> next_odom(variants.size(), 0);
  std::vector<Tracker> trackers(variants.size());
  sim::ScanSimulator simulator(s, params.seed);
  Scan scan;
  PoseRecord truth;
  int scans = 0;
  while (simulator.Next(&scan, &truth)) {
    for (size_t i = 0; i < variants.size(); ++i) {
      // Odometry known by the end of this scan, as it would be live.
      while (variants[i].odometry && next_odom[i] < odometry.size() &&
             odometry[next_odom[i]].stamp <= scan.EndTime()) {
        localizers[i]->AddOdometry(odometry[next_odom[i]++]);
      }
      trackers[i].Add(truth, localizers[i]->Process(scan));
    }
    if (max_scans > 0 && ++scans >= max_scans) break;
  }
  std::vector<RunStats> out;
  for (Tracker& t : trackers) out.push_back(t.Finish());
  return out;
}

StatusOr<RunStats> Run(const std::string& name, const sim::ScenarioParams& params,
                       const LocalizerOptions& options, int max_scans = 0) {
  StatusOr<std::vector<RunStats>> r = RunVariants(name, params, {{options, false}}, max_scans);
  if (!r.ok()) return r.status();
  return r->front();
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

// ---- The tracking table: one row per scenario, odometry variant and seed set.

double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The figures of one tracking-table cell set, and the worst of several.
struct Tracking {
  int scans = 0, after_lock = 0, status45 = 0, false_confidence = 0;
  bool locked = false;
  double in_view_share = NAN, mean_pos = NAN, max_pos = NAN, max_head = NAN;
  double lock_median = NAN, lock_max = NAN;
  int regained = 0, episodes = 0;
  std::string reasons;  // the two most frequent fail reasons of status 4/5
};

Tracking Summarize(const RunStats& s) {
  Tracking t;
  t.scans = s.scans;
  t.after_lock = s.after_lock;
  t.locked = s.locked;
  t.status45 = s.status45;
  t.false_confidence = s.false_confidence;
  t.in_view_share = s.in_view_share();
  t.mean_pos = s.mean_pos();
  t.max_pos = s.localized ? s.max_pos : NAN;
  t.max_head = s.localized ? s.max_head : NAN;
  t.lock_median = Median(s.lock_times);
  t.lock_max = s.lock_times.empty() ? NAN : *std::max_element(s.lock_times.begin(), s.lock_times.end());
  t.regained = static_cast<int>(s.lock_times.size());
  t.episodes = s.blind_episodes;
  std::vector<std::pair<int, FailReason>> by_count;
  for (const auto& [reason, count] : s.reasons) by_count.emplace_back(count, reason);
  std::sort(by_count.rbegin(), by_count.rend());
  for (size_t i = 0; i < by_count.size() && i < 2; ++i) {
    const char* word = ToString(by_count[i].second);
    // kNone on a status 4/5 scan: the localizer gives no reason.
    t.reasons +=
        (i ? ", " : "") + std::string(*word ? word : "unset") + " " + std::to_string(by_count[i].first);
  }
  return t;
}

// NaN-aware max / min: a NaN (nothing measured) loses to any number.
double Worse(double a, double b, bool larger_is_worse) {
  if (std::isnan(a)) return b;
  if (std::isnan(b)) return a;
  return larger_is_worse ? std::max(a, b) : std::min(a, b);
}

Tracking Worst(const std::vector<Tracking>& all) {
  Tracking w = all.front();
  w.reasons.clear();
  for (const Tracking& t : all) {
    w.scans = std::max(w.scans, t.scans);
    w.after_lock = std::max(w.after_lock, t.after_lock);
    w.locked = w.locked && t.locked;
    w.status45 = std::max(w.status45, t.status45);
    w.false_confidence = std::max(w.false_confidence, t.false_confidence);
    w.in_view_share = Worse(w.in_view_share, t.in_view_share, false);
    w.mean_pos = Worse(w.mean_pos, t.mean_pos, true);
    w.max_pos = Worse(w.max_pos, t.max_pos, true);
    w.max_head = Worse(w.max_head, t.max_head, true);
    w.lock_median = Worse(w.lock_median, t.lock_median, true);
    w.lock_max = Worse(w.lock_max, t.lock_max, true);
    // The seed that regained the smallest share of its episodes.
    if (static_cast<long>(t.regained) * std::max(1, w.episodes) <
        static_cast<long>(w.regained) * std::max(1, t.episodes)) {
      w.regained = t.regained;
      w.episodes = t.episodes;
    }
  }
  return w;
}

void PrintTrackingHeader() {
  std::printf(
      "\n| scenario | odometry | seeds | status 4/5 after fix | localized with >= 3 in view | false "
      "confidence "
      "| pos. mean / max (mm) | heading max (deg) | lock after blind: median / max (s), regained | "
      "main reasons (status 4/5) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
}

void PrintTrackingRow(const std::string& scenario, bool odometry, const std::string& seeds,
                      const Tracking& t) {
  const std::string fix =
      t.locked ? std::to_string(t.status45) + " / " + std::to_string(t.after_lock) : "no fix";
  const std::string share = std::isnan(t.in_view_share) ? "-" : Num(100.0 * t.in_view_share, 1) + " %";
  const std::string lock = t.episodes == 0
                               ? "- (0/0)"
                               : Num(t.lock_median, 2) + " / " + Num(t.lock_max, 2) + " (" +
                                     std::to_string(t.regained) + "/" + std::to_string(t.episodes) + ")";
  std::printf("| %s | %s | %s | %s | %s | %d | %s / %s | %s | %s | %s |\n", scenario.c_str(),
              odometry ? "yes" : "no", seeds.c_str(), fix.c_str(), share.c_str(), t.false_confidence,
              Num(t.mean_pos * 1e3, 2).c_str(), Num(t.max_pos * 1e3, 1).c_str(),
              Num(RadToDeg(t.max_head), 3).c_str(), lock.c_str(),
              t.reasons.empty() ? "-" : t.reasons.c_str());
}

// ---- Flags.

StatusOr<std::vector<int>> ParseSeeds(const std::string& text, int fallback) {
  if (text.empty()) return std::vector<int>{fallback};
  std::vector<int> seeds;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    size_t used = 0;
    int v = -1;
    try {
      v = std::stoi(item, &used);
    } catch (...) {
      used = 0;
    }
    if (used == 0 || used != item.size() || v < 0) {
      return Status::InvalidInput("--seeds: '" + item + "' is not a seed (a number >= 0)");
    }
    if (std::find(seeds.begin(), seeds.end(), v) == seeds.end()) seeds.push_back(v);
  }
  if (seeds.empty()) return Status::InvalidInput("--seeds is empty");
  return seeds;
}

// Every row's scenario name, for --only.
const std::vector<std::string>& RowNames() {
  static const std::vector<std::string> kNames = {
      "init_3",       "init_4",       "init_5",       "corridor_0.4", "corridor_0.7",
      "corridor_1.4", "corridor_2.8", "corridor_4.2", "turn_2.6",     "displaced_0",
      "displaced_10", "displaced_20", "displaced_30", "recovery",     "clutter",
      "warehouse",    "turn_ramps",   "uturn_survey", "corridor_exit"};
  return kNames;
}

StatusOr<std::set<std::string>> ParseOnly(const std::string& text) {
  std::set<std::string> only;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item.empty()) continue;
    if (std::find(RowNames().begin(), RowNames().end(), item) == RowNames().end()) {
      std::string list;
      for (const std::string& n : RowNames()) list += (list.empty() ? "" : ", ") + n;
      return Status::InvalidInput("--only: no row '" + item + "'; rows: " + list);
    }
    only.insert(item);
  }
  return only;
}

int RunBenchAccuracy() {
  LocalizerOptions circle;
  if (!FLAGS_config.empty()) {
    StatusOr<LocalizerOptions> loaded = LoadLocalizerConfig(FLAGS_config, circle);
    if (!loaded.ok()) return Fail(kName, loaded.status());
    circle = *loaded;
  }
  StatusOr<std::vector<int>> seeds = ParseSeeds(FLAGS_seeds, FLAGS_seed);
  if (!seeds.ok()) return UsageError(kName, seeds.status().message());
  if (FLAGS_seed < 0) return UsageError(kName, "--seed must be >= 0");
  StatusOr<std::set<std::string>> only = ParseOnly(FLAGS_only);
  if (!only.ok()) return UsageError(kName, only.status().message());
  auto wanted = [&](const std::string& row) { return only->empty() || only->count(row) > 0; };

  circle.extraction.centre_method = CentreMethod::kCircleFit;
  LocalizerOptions gaussian = circle;
  gaussian.extraction.centre_method = CentreMethod::kGaussian;
  const int seed = seeds->front();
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
    if (!wanted("init_" + std::to_string(pi.n))) continue;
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

  // The moving scenarios: one simulation per scenario feeds the circle-fit and
  // Gaussian localizers of the paper table and the Gaussian one with odometry
  // of the tracking table (the LiDAR-only Gaussian run serves both tables).
  std::map<std::string, std::vector<Tracking>> lidar_only, with_odometry;  // per scenario, one per seed
  std::vector<std::string> tracked;  // scenario order of the tracking table
  auto run_first_seed = [&](const std::string& name, std::vector<Variant> extra,
                            std::vector<RunStats>* out) -> Status {
    sim::ScenarioParams params;
    params.seed = seed;
    std::vector<Variant> variants = {{circle, false}, {gaussian, false}, {gaussian, true}};
    variants.insert(variants.end(), extra.begin(), extra.end());
    StatusOr<std::vector<RunStats>> r = RunVariants(name, params, variants);
    if (!r.ok()) return r.status();
    *out = std::move(r).value();
    tracked.push_back(name);
    lidar_only[name].push_back(Summarize((*out)[1]));
    with_odometry[name].push_back(Summarize((*out)[2]));
    return Status::Ok();
  };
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
  std::vector<RunStats> turn_deskew_off;  // the turn's runs without motion compensation
  for (const Row& row : rows) {
    if (!wanted(row.scenario)) continue;
    std::vector<Variant> extra;
    const bool turn = std::string(row.scenario) == "turn_2.6";
    if (turn) {
      LocalizerOptions off = circle, off_g = gaussian;
      off.motion.deskew = DeskewMode::kOff;
      off_g.motion.deskew = DeskewMode::kOff;
      extra = {{off, false}, {off_g, false}};
    }
    std::vector<RunStats> r;
    const Status st = run_first_seed(row.scenario, extra, &r);
    if (!st.ok()) return Fail(kName, st);
    std::printf("| %s | pos. mean / max, heading mean, failures | %s mm | %s | %s |\n", row.label, row.paper,
                Track(r[0]).c_str(), Track(r[1]).c_str());
    if (turn) turn_deskew_off = {r[3], r[4]};
  }
  if (!turn_deskew_off.empty()) {
    std::printf(
        "| turn 2.6 m/s, motion compensation OFF | pos. mean / max, heading mean, failures | - | %s | %s |\n",
        Track(turn_deskew_off[0]).c_str(), Track(turn_deskew_off[1]).c_str());
  }
  if (wanted("recovery")) {
    std::vector<RunStats> r;
    const Status st = run_first_seed("recovery", {}, &r);
    if (!st.ok()) return Fail(kName, st);
    std::printf(
        "| recovery (10 drives out of view) | lost episodes re-localized; false confidence | 10 of 10 | %d "
        "of %d; "
        "%d | %d of %d; %d |\n",
        r[0].relocalized, r[0].lost_episodes, r[0].false_confidence, r[1].relocalized, r[1].lost_episodes,
        r[1].false_confidence);
  }
  for (const char* name : {"clutter", "warehouse"}) {
    if (!wanted(name)) continue;
    std::vector<RunStats> r;
    const Status st = run_first_seed(name, {}, &r);
    if (!st.ok()) return Fail(kName, st);
    const RunStats &a = r[0], &b = r[1];
    std::printf(
        "| %s | false confidence; localized share; pos. mean / max | 0 (target) | %d; %.1f %%; %s / %s mm | "
        "%d; %.1f %%; %s / %s mm |\n",
        name, a.false_confidence, 100.0 * a.localized / std::max(1, a.scans),
        Num(a.mean_pos() * 1e3, 2).c_str(), Num(a.max_pos * 1e3, 1).c_str(), b.false_confidence,
        100.0 * b.localized / std::max(1, b.scans), Num(b.mean_pos() * 1e3, 2).c_str(),
        Num(b.max_pos * 1e3, 1).c_str());
  }
  // Issue 10's harder drives (realistic scanner, ramped corners, weak geometry).
  const Row hard[] = {{"turn_ramps", "turn_ramps: 2.6 m/s, 6 corners + S-bend, 0.3 s yaw ramps", "-"},
                      {"uturn_survey", "uturn_survey: 1 m/s, U-turns, 12 m reverse", "-"},
                      {"corridor_exit", "corridor_exit: weak geometry behind, 15 s blind", "-"}};
  for (const Row& row : hard) {
    if (!wanted(row.scenario)) continue;
    std::vector<RunStats> r;
    const Status st = run_first_seed(row.scenario, {}, &r);
    if (!st.ok()) return Fail(kName, st);
    std::printf("| %s | pos. mean / max, heading mean, failures | %s | %s | %s |\n", row.label, row.paper,
                Track(r[0]).c_str(), Track(r[1]).c_str());
  }

  // The other seeds: the Gaussian localizer LiDAR-only and with odometry.
  for (size_t k = 1; k < seeds->size(); ++k) {
    for (const std::string& name : tracked) {
      sim::ScenarioParams params;
      params.seed = (*seeds)[k];
      StatusOr<std::vector<RunStats>> r = RunVariants(name, params, {{gaussian, false}, {gaussian, true}});
      if (!r.ok()) return Fail(kName, r.status());
      lidar_only[name].push_back(Summarize((*r)[0]));
      with_odometry[name].push_back(Summarize((*r)[1]));
    }
  }
  std::string seed_list;
  for (int s : *seeds) seed_list += (seed_list.empty() ? "" : ",") + std::to_string(s);
  if (!tracked.empty()) {
    PrintTrackingHeader();
    for (bool odometry : {false, true}) {
      for (const std::string& name : tracked) {
        const std::vector<Tracking>& all = odometry ? with_odometry[name] : lidar_only[name];
        PrintTrackingRow(name, odometry, std::to_string(seed), all.front());
        if (all.size() > 1) PrintTrackingRow(name, odometry, "worst of " + seed_list, Worst(all));
      }
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::fprintf(stderr, "reflo bench-accuracy: seed%s %s, %.1f s\n", seeds->size() > 1 ? "s" : "",
               seed_list.c_str(), seconds);
  return 0;
}

}  // namespace

static CommandRegistrar bench_accuracy_registrar(
    "bench-accuracy",
    "simulated scenarios -> accuracy table beside the paper's, tracking with and without odometry",
    {"seed", "seeds", "only", "config"}, RunBenchAccuracy);

}  // namespace reflo::cli
