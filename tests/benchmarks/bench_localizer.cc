// Per-scan cost of the localizer's stages on a 1440-beam scan with 15 visible
// reflectors: extraction, matching, solve, the whole step (100- vs
// 10,000-reflector maps: the extra reflectors are out of range, so only the
// map index's cost can differ), and global initialization on a 300-reflector map.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "../core/synthetic_scan.h"
#include "reflo/core/initializer.h"
#include "reflo/core/localizer.h"
#include "reflo/core/matcher.h"
#include "reflo/core/motion_model.h"
#include "reflo/core/pose_solver.h"
#include "reflo/core/reflector_extractor.h"

namespace reflo {
namespace {

const Pose2 kTruth(0.3, -0.2, 0.4);

// 15 reflectors within 3..12 m of the origin, the rest 40..500 m away
// (beyond the synthetic background at 25 m: never seen).
ReflectorMap MakeMap(int total, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> a(-kPi, kPi), near(3.0, 12.0), far(40.0, 500.0);
  std::vector<Eigen::Vector2d> p;
  for (int i = 0; i < total; ++i) {
    const double r = i < 15 ? near(rng) : far(rng), t = a(rng);
    p.push_back({r * std::cos(t), r * std::sin(t)});
  }
  return testing::MakeMap(p);
}

std::vector<Scan> MakeScans(const ReflectorMap& map, int n) {
  testing::SyntheticScanner scanner;
  scanner.range_sigma = 0.003;
  std::mt19937 rng(3);
  std::vector<Scan> scans;
  for (int i = 0; i < n; ++i)
    scans.push_back(testing::MakeScan(scanner, map, kTruth, Eigen::Vector3d::Zero(), 0.0, &rng));
  return scans;
}

void BM_Extraction(benchmark::State& state) {
  const ReflectorMap map = MakeMap(100, 1);
  const std::vector<Scan> scans = MakeScans(map, 8);
  ReflectorExtractor extractor{ExtractorOptions{}};
  std::vector<Detection> detections;
  detections.reserve(256);
  int i = 0;
  for (auto _ : state) {
    extractor.Extract(scans[i++ % scans.size()], &detections);
    benchmark::DoNotOptimize(detections.data());
  }
  state.counters["detections"] = detections.size();
}
BENCHMARK(BM_Extraction);

void BM_Matching(benchmark::State& state) {
  const ReflectorMap map = MakeMap(static_cast<int>(state.range(0)), 1);
  const MapIndex index(map, 2.0);
  NavigationMatcher matcher({}, &index, 256);
  std::vector<Eigen::Vector2d> seen;
  for (int i = 0; i < 15; ++i) seen.push_back(kTruth.inverse() * map.reflectors[i].position);
  std::vector<Match> matches;
  matches.reserve(256);
  const Pose2 predicted(kTruth.x + 0.02, kTruth.y - 0.01, kTruth.theta + 0.003);
  for (auto _ : state) {
    matcher.Associate(seen, predicted, 1.0, &matches);
    benchmark::DoNotOptimize(matches.data());
  }
  state.counters["matched"] = matches.size();
}
BENCHMARK(BM_Matching)->Arg(100)->Arg(10000);

void BM_Solve(benchmark::State& state) {
  const ReflectorMap map = MakeMap(100, 1);
  std::vector<PointPair> pairs;
  std::vector<RangeBearing> obs;
  for (int i = 0; i < 15; ++i) {
    const Eigen::Vector2d p = kTruth.inverse() * map.reflectors[i].position;
    pairs.push_back({p, map.reflectors[i].position, 1.0});
    obs.push_back({map.reflectors[i].position, p.norm(), std::atan2(p.y(), p.x())});
  }
  const bool with_gn = state.range(0) != 0;
  GaussNewtonOptions gn;
  for (auto _ : state) {
    Pose2 T;
    double rms;
    SolveRigid2D(pairs.data(), 15, &T, &rms);
    if (with_gn) {
      Eigen::Matrix3d cov;
      RefinePoseRangeBearing(obs.data(), 15, gn, &T, &cov, &rms);
    }
    benchmark::DoNotOptimize(T);
  }
}
BENCHMARK(BM_Solve)->Arg(0)->Arg(1)->ArgNames({"gauss_newton"});

void BM_WholeStep(benchmark::State& state) {
  const ReflectorMap map = MakeMap(static_cast<int>(state.range(0)), 1);
  std::vector<Scan> scans = MakeScans(map, 8);
  auto loc = std::move(*Localizer::Create({}, map, nullptr, Pose2()));
  loc->SetPose(kTruth, -0.05);
  double t = 0.0;
  int i = 0, localized = 0, n = 0;
  for (auto _ : state) {
    Scan& scan = scans[i++ % scans.size()];
    scan.stamp = t;
    t += 0.05;
    const LocalizationResult& r = loc->Process(scan);
    localized += IsLocalized(r.status);
    ++n;
  }
  state.counters["localized_share"] = n ? static_cast<double>(localized) / n : 0.0;
}
BENCHMARK(BM_WholeStep)->Arg(100)->Arg(10000)->ArgNames({"map"});

// A steady 1 rad/s turn at 2.6 m/s around the origin (radius 2.6 m) through
// the 100-reflector map, LiDAR only: what a turning scan costs (while turning,
// every scan also estimates its own yaw rate). 126 scans, one revolution; the
// pose is set again at each lap.
void BM_WholeStepTurning(benchmark::State& state) {
  const ReflectorMap map = MakeMap(100, 1);
  const Eigen::Vector3d twist(2.6, 0.0, 1.0);
  const Pose2 start(0.0, -2.6, 0.0);
  testing::SyntheticScanner scanner;
  scanner.range_sigma = 0.003;
  std::mt19937 rng(3);
  std::vector<Scan> scans;
  std::vector<Pose2> starts;
  for (int i = 0; i < 126; ++i) {
    starts.push_back(start * ExpSE2(twist, 0.05 * i));
    scans.push_back(testing::MakeScan(scanner, map, starts.back(), twist, 0.05 * i, &rng));
  }
  auto loc = std::move(*Localizer::Create({}, map, nullptr, Pose2()));
  int i = 0, localized = 0, n = 0;
  double lap_start = 0.0;
  for (auto _ : state) {
    const int k = i++ % static_cast<int>(scans.size());
    if (k == 0) {
      state.PauseTiming();
      lap_start = 1000.0 * (i / static_cast<int>(scans.size()));
      for (Scan& s : scans) s.stamp = lap_start + 0.05 * (&s - scans.data());
      loc->SetPose(starts[0] * ExpSE2(twist, -0.05 + scans[0].EndTime() - scans[0].stamp), lap_start - 0.05 +
                   scans[0].EndTime() - scans[0].stamp);
      state.ResumeTiming();
    }
    const LocalizationResult& r = loc->Process(scans[k]);
    localized += IsLocalized(r.status);
    ++n;
  }
  state.counters["localized_share"] = n ? static_cast<double>(localized) / n : 0.0;
}
BENCHMARK(BM_WholeStepTurning);

void BM_GlobalInit300(benchmark::State& state) {
  // 300 reflectors at random over a 60 x 40 m hall; the LiDAR sees those within 15 m.
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> ux(0.0, 60.0), uy(0.0, 40.0);
  std::vector<Eigen::Vector2d> p;
  for (int i = 0; i < 300; ++i) p.push_back({ux(rng), uy(rng)});
  const ReflectorMap map = testing::MakeMap(p);
  Initializer init({}, map, 2.0);
  const Pose2 T(31.0, 18.0, 1.0);
  std::vector<Eigen::Vector2d> seen;
  std::normal_distribution<double> noise(0.0, 0.003);
  for (const auto& q : p) {
    const Eigen::Vector2d l = T.inverse() * q;
    if (l.norm() < 15.0) seen.push_back(l + Eigen::Vector2d(noise(rng), noise(rng)));
  }
  InitResult r;
  for (auto _ : state) {
    r = init.Run(seen);
    benchmark::DoNotOptimize(r);
  }
  state.counters["detections"] = seen.size();
  state.counters["locked_right"] =
      r.outcome == InitOutcome::kLocked && (r.T_map_lidar.translation() - T.translation()).norm() < 0.02;
  state.counters["hypotheses"] = r.hypotheses;
}
BENCHMARK(BM_GlobalInit300)->Unit(benchmark::kMillisecond);

// 300 reflectors at random over a 60 x 40 m hall (the global-init map) and
// what a LiDAR at T sees of them within 15 m, with 3 mm noise.
struct Hall300 {
  ReflectorMap map;
  std::vector<Eigen::Vector2d> seen;
  Pose2 T{31.0, 18.0, 1.0};
  Hall300() {
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> ux(0.0, 60.0), uy(0.0, 40.0);
    std::vector<Eigen::Vector2d> p;
    for (int i = 0; i < 300; ++i) p.push_back({ux(rng), uy(rng)});
    map = testing::MakeMap(p);
    std::normal_distribution<double> noise(0.0, 0.003);
    for (const auto& q : p) {
      const Eigen::Vector2d l = T.inverse() * q;
      if (l.norm() < 15.0) seen.push_back(l + Eigen::Vector2d(noise(rng), noise(rng)));
    }
  }
};

void BM_Relocalize300(benchmark::State& state) {
  // The in-track relocalization: the same search as global initialization,
  // restricted to a 1.55 m region around a prediction 0.5 m off (heading free).
  const Hall300 hall;
  Initializer init({}, hall.map, 2.0);
  const SearchRegion region{hall.T.translation() + Eigen::Vector2d(0.3, -0.4), 1.55};
  InitResult r;
  for (auto _ : state) {
    r = init.Run(hall.seen, &region);
    benchmark::DoNotOptimize(r);
  }
  state.counters["detections"] = hall.seen.size();
  state.counters["locked_right"] =
      r.outcome == InitOutcome::kLocked && (r.T_map_lidar.translation() - hall.T.translation()).norm() < 0.02;
}
BENCHMARK(BM_Relocalize300)->Unit(benchmark::kMillisecond);

void BM_WholeStepRelocalizing300(benchmark::State& state) {
  // A whole step whose prediction is 8 deg off (1.4 m at 10 m: no gated match),
  // so it relocalizes: SetPose, then a synthetic scan of the 300-reflector hall.
  const Hall300 hall;
  testing::SyntheticScanner scanner;
  scanner.background = 15.0;  // the walls hide what is farther
  const Scan scan = testing::MakeScan(scanner, hall.map, hall.T, Eigen::Vector3d::Zero(), 0.0);
  auto loc = std::move(*Localizer::Create({}, hall.map, nullptr, Pose2()));
  const Pose2 off(hall.T.x, hall.T.y, hall.T.theta + 0.14);
  int localized = 0, n = 0, last_reason = 0, detected = 0;
  double t = 0.0;
  for (auto _ : state) {
    loc->SetPose(off, t - 0.05);
    Scan s = scan;
    s.stamp = t;
    t += 0.05;
    const LocalizationResult& r = loc->Process(s);
    localized += IsLocalized(r.status);
    last_reason = static_cast<int>(r.reason);
    detected = r.detected;
    ++n;
  }
  state.counters["localized_share"] = n ? static_cast<double>(localized) / n : 0.0;
  state.counters["reason"] = last_reason;
  state.counters["detected"] = detected;
}
BENCHMARK(BM_WholeStepRelocalizing300)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace reflo

BENCHMARK_MAIN();
