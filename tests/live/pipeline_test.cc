// The live pipeline with a scripted localizer (overload, silence, warm start,
// state saves) and with the real localizer on a simulated static scene for a
// long, faster-than-real-time memory check.
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "live_test_util.h"
#include "reflo/core/fail_reason.h"
#include "reflo/core/localizer.h"
#include "reflo/live/live_pipeline.h"
#include "reflo/live/net.h"
#include "reflo/live/state_file.h"
#include "reflo/sim/scan_simulator.h"
#include "reflo/sim/scenario.h"

namespace reflo::live {
namespace {

using testing::DeliveredNow;
using testing::SyntheticScan;
using testing::WaitFor;

// Localizer stand-in: fixed pose, optional delay per scan. With permits set
// (>= 0), each Process() waits for one permit, so a test decides when the
// localizer is busy instead of racing a sleep against the scheduler. Status
// and reason of the k-th Process() come from script_ when it has a k-th entry
// (set before Start()), else status 1.
class ScriptedLocalizer : public Localizer {
 public:
  explicit ScriptedLocalizer(double delay_s = 0.0) : delay_s_(delay_s) {}
  const LocalizationResult& Process(const Scan& scan) override {
    ++entered_;
    for (int p = permits_.load(); p >= 0; p = permits_.load()) {
      if (p > 0 && permits_.compare_exchange_weak(p, p - 1)) break;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    if (delay_s_ > 0) std::this_thread::sleep_for(std::chrono::duration<double>(delay_s_));
    result_.stamp = scan.EndTime();
    result_.T_map_vehicle = Pose2(1.0 + processed_ * 0.01, 2.0, 0.1);
    const size_t k = static_cast<size_t>(processed_.load());
    result_.status = k < script_.size() ? script_[k].first : NavStatus::kExcellent;
    result_.reason = k < script_.size() ? script_[k].second : FailReason::kNone;
    result_.velocity = Eigen::Vector3d(0.2, 0.0, 0.0);
    result_.matched = 5;
    ++processed_;
    return result_;
  }
  void AddOdometry(const OdomSample&) override {}
  void SetPose(const Pose2& pose, double stamp) override {
    set_pose_ = pose;
    set_pose_stamp_ = stamp;
    ++set_pose_calls_;
  }
  void RequestReinitialization() override {}
  std::atomic<int> processed_{0}, set_pose_calls_{0};
  std::atomic<int> entered_{0};   // Process() calls begun
  std::atomic<int> permits_{-1};  // -1: no gate
  Pose2 set_pose_;
  double set_pose_stamp_ = 0;
  std::vector<std::pair<NavStatus, FailReason>> script_;

 private:
  double delay_s_;
  LocalizationResult result_;
};

class RecordingSinks : public PipelineSinks {
 public:
  void PublishCan(const LocalizationResult& r) override {
    std::lock_guard<std::mutex> l(mu);
    can.push_back(r);
  }
  void Log(const ScanOutcome& o) override {
    std::lock_guard<std::mutex> l(mu);
    rows.push_back({o.end_stamp, o.fate, o.result.status, o.result.reason});
  }
  void SaveState(const LocalizationResult& r) override {
    std::lock_guard<std::mutex> l(mu);
    saves.push_back(r.stamp);
  }
  struct Row {
    double stamp;
    ScanFate fate;
    NavStatus status;
    FailReason reason;
  };
  std::mutex mu;
  std::vector<LocalizationResult> can;
  std::vector<Row> rows;
  std::vector<double> saves;
};


TEST(LivePipelineTest, EveryScanIsLoggedInOrderAndTheNewestWinsUnderOverload) {
  // Five bursts of 8 scans, each arriving while the localizer is busy with the
  // burst's first: 6 are dropped, the newest (8th) is processed next.
  ScriptedLocalizer localizer;
  localizer.permits_ = 0;
  RecordingSinks sinks;
  LivePipeline p(PipelineOptions{}, &localizer, &sinks);
  p.Start();
  constexpr int kBursts = 5, kPerBurst = 8;
  for (int b = 0; b < kBursts; ++b) {
    p.Submit(DeliveredNow(b * kPerBurst));
    ASSERT_TRUE(WaitFor([&] { return localizer.entered_ == 2 * b + 1; }, 5.0));  // busy with it
    for (int j = 1; j < kPerBurst; ++j) p.Submit(DeliveredNow(b * kPerBurst + j));
    localizer.permits_ += 1;  // finish the first; the newest is taken next
    ASSERT_TRUE(WaitFor([&] { return localizer.entered_ == 2 * b + 2; }, 5.0));
    localizer.permits_ += 1;
    ASSERT_TRUE(WaitFor([&] { return localizer.processed_ == 2 * b + 2; }, 5.0));
  }
  ASSERT_TRUE(WaitFor([&] { return p.counters().processed + p.counters().dropped_overload == 40; }, 5.0));
  p.Stop();
  const PipelineCounters c = p.counters();
  EXPECT_EQ(c.delivered, 40u);
  EXPECT_EQ(c.processed, 10u);
  EXPECT_EQ(c.dropped_overload, 30u);
  // The last scan submitted is always processed: the newest wins.
  std::lock_guard<std::mutex> l(sinks.mu);
  ASSERT_FALSE(sinks.rows.empty());
  EXPECT_EQ(sinks.rows.back().fate, ScanFate::kProcessed);
  EXPECT_NEAR(sinks.rows.back().stamp, SyntheticScan(39).EndTime(), 1e-9);
  // A row per delivered scan (the drop list keeps up to 16 between two
  // localizer runs, more than the 6 of a burst), in order.
  EXPECT_EQ(sinks.rows.size(), 40u);
  for (size_t i = 1; i < sinks.rows.size(); ++i) EXPECT_GT(sinks.rows[i].stamp, sinks.rows[i - 1].stamp);
  for (size_t i = 0; i < sinks.rows.size(); ++i) {
    const bool newest_or_first = i % kPerBurst == 0 || i % kPerBurst == kPerBurst - 1;
    EXPECT_EQ(sinks.rows[i].fate, newest_or_first ? ScanFate::kProcessed : ScanFate::kDroppedOverload) << i;
    // Dropped after a processed scan: the prediction, status 4.
    if (!newest_or_first) {
      EXPECT_EQ(sinks.rows[i].status, NavStatus::kMismatch) << i;
      EXPECT_EQ(sinks.rows[i].reason, FailReason::kInvalidScan) << i;  // never reached the localizer
    }
  }
  EXPECT_EQ(c.reasons[FailReasonCode(FailReason::kInvalidScan)], 30u);
  EXPECT_EQ(c.reasons[FailReasonCode(FailReason::kNone)], 10u);
}

TEST(LivePipelineTest, StatusFlagsDropOrDegradeTheScan) {
  ScriptedLocalizer localizer;
  RecordingSinks sinks;
  LivePipeline p(PipelineOptions{}, &localizer, &sinks);
  p.Start();
  p.Submit(DeliveredNow(0));
  ASSERT_TRUE(WaitFor([&] { return p.counters().processed == 1; }, 2.0));
  p.Submit(DeliveredNow(1, 1u << 2));   // invalid data: dropped, prediction status 4
  ASSERT_TRUE(WaitFor([&] { return p.counters().dropped_flags == 1; }, 2.0));
  p.Submit(DeliveredNow(2, 1u << 30));  // device defect: status 5
  ASSERT_TRUE(WaitFor([&] { return p.counters().defect == 1; }, 2.0));
  p.Submit(DeliveredNow(3, 1u << 11));  // a warning only: processed
  ASSERT_TRUE(WaitFor([&] { return p.counters().processed == 2; }, 2.0));
  p.Stop();
  std::lock_guard<std::mutex> l(sinks.mu);
  ASSERT_EQ(sinks.rows.size(), 4u);
  EXPECT_EQ(sinks.rows[1].fate, ScanFate::kDroppedFlags);
  EXPECT_EQ(sinks.rows[1].status, NavStatus::kMismatch);
  EXPECT_EQ(sinks.rows[1].reason, FailReason::kInvalidScan);
  EXPECT_EQ(sinks.rows[2].fate, ScanFate::kDeviceDefect);
  EXPECT_EQ(sinks.rows[2].status, NavStatus::kFailure);
  EXPECT_EQ(sinks.rows[2].reason, FailReason::kInvalidScan);
  EXPECT_EQ(sinks.rows[3].fate, ScanFate::kProcessed);
  EXPECT_EQ(sinks.rows[3].reason, FailReason::kNone);
}

TEST(LivePipelineTest, ReasonsReachTheSinksAndAreCountedPerDeliveredScan) {
  ScriptedLocalizer localizer;
  localizer.script_ = {{NavStatus::kNotLocalized, FailReason::kNoDetections},
                       {NavStatus::kExcellent, FailReason::kNone},
                       {NavStatus::kMismatch, FailReason::kWeakGeometry},
                       {NavStatus::kFailure, FailReason::kJump},
                       {NavStatus::kMismatch, FailReason::kWeakGeometry}};
  RecordingSinks sinks;
  LivePipeline p(PipelineOptions{}, &localizer, &sinks);
  p.Start();
  // One at a time (no overload drops): five processed, one dropped by its status flags.
  for (int j = 0; j < 6; ++j) {
    p.Submit(DeliveredNow(j, j == 3 ? 1u << 2 : 0u));
    ASSERT_TRUE(WaitFor([&] { return p.counters().processed + p.counters().dropped_flags == j + 1u; }, 2.0));
  }
  p.Stop();
  const PipelineCounters c = p.counters();
  std::array<uint64_t, kNumFailReasons> expected{};
  expected[FailReasonCode(FailReason::kNone)] = 1;
  expected[FailReasonCode(FailReason::kNoDetections)] = 1;
  expected[FailReasonCode(FailReason::kWeakGeometry)] = 2;
  expected[FailReasonCode(FailReason::kJump)] = 1;
  expected[FailReasonCode(FailReason::kInvalidScan)] = 1;  // the flag-dropped scan
  EXPECT_EQ(c.reasons, expected);
  std::lock_guard<std::mutex> l(sinks.mu);
  ASSERT_EQ(sinks.rows.size(), 6u);
  const FailReason rows[] = {FailReason::kNoDetections, FailReason::kNone, FailReason::kWeakGeometry,
                             FailReason::kInvalidScan,  FailReason::kJump, FailReason::kWeakGeometry};
  for (size_t i = 0; i < 6; ++i) EXPECT_EQ(sinks.rows[i].reason, rows[i]) << i;
  // What went on the bus carries the reason too (the quality frame's byte 6): each
  // published result that of its scan's row; a silence prediction between two scans
  // (a slow scheduler) says invalid_scan.
  ASSERT_FALSE(sinks.can.empty());
  size_t matched = 0;
  for (const LocalizationResult& r : sinks.can) {
    bool found = false;
    for (const auto& row : sinks.rows) {
      if (row.stamp != r.stamp) continue;
      EXPECT_EQ(r.reason, row.reason) << r.stamp;
      found = true;
    }
    if (!found) {
      EXPECT_EQ(r.reason, FailReason::kInvalidScan) << r.stamp;
    }
    matched += found ? 1 : 0;
  }
  EXPECT_GE(matched, 1u);
  // The last scan is the newest of its batch: always published.
  bool last_published = false;
  for (const LocalizationResult& r : sinks.can) last_published |= r.stamp == sinks.rows.back().stamp;
  EXPECT_TRUE(last_published);
}

TEST(LivePipelineTest, SilencePublishesThePredictionWithStatus4Then5) {
  ScriptedLocalizer localizer;
  RecordingSinks sinks;
  PipelineOptions o;
  o.lost_after_s = 0.3;
  LivePipeline p(o, &localizer, &sinks);
  p.Start();
  p.Submit(DeliveredNow(0));
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  p.Stop();
  std::lock_guard<std::mutex> l(sinks.mu);
  ASSERT_GE(sinks.can.size(), 4u);
  EXPECT_EQ(sinks.can[0].status, NavStatus::kExcellent);
  EXPECT_EQ(sinks.can[1].status, NavStatus::kMismatch);  // first silence: predicting
  EXPECT_EQ(sinks.can[1].reason, FailReason::kInvalidScan);               // no scan came
  EXPECT_GT(sinks.can[1].T_map_vehicle.x, sinks.can[0].T_map_vehicle.x);  // moved at 0.2 m/s
  EXPECT_EQ(sinks.can.back().status, NavStatus::kFailure);  // lost after 0.3 s
  EXPECT_EQ(sinks.rows.size(), 1u);  // silence writes no CSV rows
  EXPECT_GT(p.counters().stale_publishes, 0u);
}

TEST(LivePipelineTest, WarmStartAndStateSavesAtMostOncePerPeriod) {
  ScriptedLocalizer localizer(0.0);
  RecordingSinks sinks;
  PipelineOptions o;
  o.state_period_s = 0.2;
  LivePipeline p(o, &localizer, &sinks, Pose2(4.0, 5.0, 0.5));
  p.Start();
  const double t0 = MonoNow();
  for (int j = 0; j < 60; ++j) {
    p.Submit(DeliveredNow(j));
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(WaitFor([&] { return p.counters().processed + p.counters().dropped_overload == 60; }, 5.0));
  const double elapsed = MonoNow() - t0;
  p.Stop();
  EXPECT_EQ(localizer.set_pose_calls_, 1);
  EXPECT_NEAR(localizer.set_pose_.x, 4.0, 1e-12);
  EXPECT_NEAR(localizer.set_pose_stamp_, SyntheticScan(0).stamp, 1e-9);
  std::lock_guard<std::mutex> l(sinks.mu);
  EXPECT_GE(sinks.saves.size(), 1u);
  EXPECT_LE(sinks.saves.size(), static_cast<size_t>(elapsed / 0.2) + 1);
}

TEST(StateFileTest, RoundTripAndMalformedFiles) {
  const std::string path = ::testing::TempDir() + "/reflo_state_test.state";
  SavedState s{5663.5, Pose2(1.25, -2.5, 0.75), NavStatus::kGood};
  ASSERT_TRUE(SaveState(path, s).ok());
  auto r = LoadState(path);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_NEAR(r->T_map_vehicle.x, 1.25, 1e-6);
  EXPECT_NEAR(r->T_map_vehicle.theta, 0.75, 1e-6);
  EXPECT_EQ(r->status, NavStatus::kGood);
  EXPECT_EQ(LoadState(path + ".missing").status().code(), StatusCode::kNotFound);
  for (const char* bad : {"", "# reflo-state 2\n1 2 3 4 1\n", "# reflo-state 1\n", "# reflo-state 1\n1 2 x 4 1\n",
                          "# reflo-state 1\n1 2 3 4 9\n", "# reflo-state 1\n1 2 3 nan 1\n", "# reflo-state 1\n1 2 3 4 1 5\n"}) {
    std::ofstream(path) << bad;
    auto b = LoadState(path);
    ASSERT_FALSE(b.ok()) << bad;
    EXPECT_EQ(b.status().code(), StatusCode::kInvalidInput);
    EXPECT_NE(b.status().message().find(path), std::string::npos);
  }
  std::remove(path.c_str());
}

long VmRssKb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}

class NullSinks : public PipelineSinks {
 public:
  void PublishCan(const LocalizationResult&) override { ++cycles; }
  void Log(const ScanOutcome& o) override { localized += IsLocalized(o.result.status) ? 1 : 0; }
  void SaveState(const LocalizationResult&) override {}
  std::atomic<uint64_t> cycles{0}, localized{0};
};

// One hour of scans at 20 Hz (72,000) through the pipeline and the real
// localizer, far faster than real time: resident memory must stay flat.
TEST(LivePipelineMemoryTest, AnHourOfScansKeepsResidentMemoryFlat) {
#if defined(REFLO_SANITIZE_BUILD) || defined(__SANITIZE_ADDRESS__)  // the latter: gcc alone
  GTEST_SKIP() << "ASan's quarantine keeps freed memory resident: RSS says nothing here";
#endif
  sim::ScenarioParams params;
  auto scenario = sim::MakeScenario("init_3", params);
  ASSERT_TRUE(scenario.ok()) << scenario.status().message();
  sim::ScanSimulator simulator(*scenario, 1);
  std::vector<Scan> scans;
  Scan scan;
  PoseRecord truth;
  while (scans.size() < 40 && simulator.Next(&scan, &truth)) scans.push_back(scan);
  ASSERT_FALSE(scans.empty());
  const double span = scans.back().stamp - scans.front().stamp + 0.05;
  auto localizer = Localizer::Create(LocalizerOptions{}, scenario->map,
                                     scenario->init_map ? &*scenario->init_map : nullptr,
                                     scenario->nominal_mount.T_vehicle_lidar);
  ASSERT_TRUE(localizer.ok()) << localizer.status().message();
  NullSinks sinks;
  LivePipeline p(PipelineOptions{}, localizer->get(), &sinks);
  p.Start();
  constexpr int kScans = 72000;
  constexpr int kWarmup = 5000;
  long rss_warm = 0;
  for (int i = 0; i < kScans; ++i) {
    AssembledScan a;
    a.scan = scans[i % scans.size()];
    const double shift = (i / static_cast<int>(scans.size())) * span;  // the static scene repeats, time goes on
    a.scan.stamp += shift;
    a.num_points_scan = a.points_received = a.scan.size();
    a.scan_frequency_hz = 20.0;
    a.host_rx_mono = MonoNow();
    // Wait for the localizer before the next scan so that every scan is processed.
    while (p.counters().processed + p.counters().dropped_overload < static_cast<uint64_t>(i)) std::this_thread::yield();
    p.Submit(std::move(a));
    if (i == kWarmup) rss_warm = VmRssKb();
  }
  ASSERT_TRUE(WaitFor([&] { return p.counters().processed + p.counters().dropped_overload == kScans; }, 10.0));
  const long rss_end = VmRssKb();
  p.Stop();
  const PipelineCounters c = p.counters();
  EXPECT_EQ(c.delivered, static_cast<uint64_t>(kScans));
  EXPECT_GT(c.localized, static_cast<uint64_t>(kScans * 9 / 10));
  // Measured: 296 kB growth from scan 5,000 to 72,000 (allocator noise); bound 2 MB.
  std::printf("VmRSS after %d scans: %ld kB, after %d: %ld kB (growth %ld kB)\n", kWarmup, rss_warm, kScans,
              rss_end, rss_end - rss_warm);
  EXPECT_LT(rss_end - rss_warm, 2048);
}

}  // namespace
}  // namespace reflo::live
