// Tracking through the simulator's hard drives (issue 10): corner yaw-rate
// ramps, U-turns and a reverse leg, weak geometry and blind stretches, with and
// without wheel odometry. Tolerances are the measured values (seed noted) with
// a stated margin; the same figures are in the README's second accuracy table.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "reflo/core/localizer.h"
#include "reflo/sim/scan_simulator.h"
#include "reflo/sim/scenario.h"

namespace reflo {
namespace {

struct TrackStats {
  int scans = 0;
  int lost_after_lock = 0;    // status 4/5 after the first fix
  int in_view = 0;            // scans with >= 3 mapped reflectors hit
  int in_view_localized = 0;  // ... of them status 1-3
  int localized = 0, false_confidence = 0, unexplained = 0;
  double sum_pos = 0, max_pos = 0, max_head = 0;
  // Lock after a blind stretch (>= 0.5 s with fewer than 3 in view): from the
  // first scan with 3 or more in view to the first localized one, s.
  std::vector<double> relock;
  // Scans with 3 or more in view not localized within 0.5 s after such a lock.
  int flicker = 0;
  double mean_pos() const { return localized ? sum_pos / localized : 0.0; }
  double share() const { return in_view ? static_cast<double>(in_view_localized) / in_view : 0.0; }
};

TrackStats Drive(const std::string& name, uint64_t seed, bool odometry, const LocalizerOptions& options = {}) {
  TrackStats st;
  sim::ScenarioParams params;
  params.seed = seed;
  auto s = sim::MakeScenario(name, params);
  EXPECT_TRUE(s.ok()) << s.status().message();
  if (!s.ok()) return st;
  auto loc =
      Localizer::Create(options, s->map, s->init_map ? &*s->init_map : nullptr, s->nominal_mount.T_vehicle_lidar);
  EXPECT_TRUE(loc.ok()) << loc.status().message();
  if (!loc.ok()) return st;
  const std::vector<OdomSample> odom =
      odometry ? sim::SimulateOdometry(*s, 0.0, seed) : std::vector<OdomSample>();
  size_t next_odom = 0;
  sim::ScanSimulator simulator(*s, seed);
  Scan scan;
  PoseRecord truth;
  bool locked = false;
  double blind_since = -1.0, relock_from = -1.0, relocked_at = -1.0;
  while (simulator.Next(&scan, &truth)) {
    while (next_odom < odom.size() && odom[next_odom].stamp <= scan.EndTime())
      (*loc)->AddOdometry(odom[next_odom++]);
    const LocalizationResult& r = (*loc)->Process(scan);
    ++st.scans;
    const bool ok = IsLocalized(r.status);
    if (!ok && r.reason == FailReason::kNone) ++st.unexplained;
    if (truth.matched >= 3) {
      ++st.in_view;
      st.in_view_localized += ok;
      if (blind_since >= 0.0 && r.stamp - blind_since >= 0.5 && relock_from < 0.0) relock_from = r.stamp;
      blind_since = -1.0;
    } else if (blind_since < 0.0) {
      blind_since = r.stamp;
    }
    if (relock_from >= 0.0 && ok) {
      st.relock.push_back(r.stamp - relock_from);
      relock_from = -1.0;
      relocked_at = r.stamp;
    }
    if (relocked_at >= 0.0 && r.stamp - relocked_at < 0.5 && truth.matched >= 3 && !ok) ++st.flicker;
    locked = locked || ok;
    if (locked && (r.status == NavStatus::kMismatch || r.status == NavStatus::kFailure)) ++st.lost_after_lock;
    if (!ok) continue;
    const double pos = (r.T_map_vehicle.translation() - truth.T_map_vehicle.translation()).norm();
    const double head = std::abs(NormalizeAngle(r.T_map_vehicle.theta - truth.T_map_vehicle.theta));
    ++st.localized;
    st.sum_pos += pos;
    st.max_pos = std::max(st.max_pos, pos);
    st.max_head = std::max(st.max_head, head);
    if (pos > 0.10 || head > DegToRad(1.0)) ++st.false_confidence;
  }
  std::printf(
      "%s seed %d %s: status 4/5 %d, localized with >= 3 in view %.1f %%, mean %.2f mm, max %.1f mm, "
      "heading max %.3f deg, false confidence %d, lock max %.2f s, not localized after a lock %d\n",
      name.c_str(), static_cast<int>(seed), odometry ? "odometry" : "LiDAR only", st.lost_after_lock,
      100.0 * st.share(), 1e3 * st.mean_pos(), 1e3 * st.max_pos, RadToDeg(st.max_head), st.false_confidence,
      st.relock.empty() ? 0.0 : *std::max_element(st.relock.begin(), st.relock.end()), st.flicker);
  return st;
}

TEST(TrackingSimTest, TurnRampsWithoutOdometryNeverLosesLock) {
  // Measured (seeds 1, 2): 0 status 4/5, mean 2.10 / 2.17 mm, max 8.9 / 9.4 mm,
  // heading max 0.192 / 0.188 deg (0.204 / 0.248 before every turning scan's own
  // yaw rate was estimated). Margins: the 4 mm and 15 mm; heading 1.3x.
  for (uint64_t seed : {1, 2}) {
    const TrackStats st = Drive("turn_ramps", seed, false);
    EXPECT_EQ(st.lost_after_lock, 0) << seed;
    EXPECT_EQ(st.false_confidence, 0) << seed;
    EXPECT_EQ(st.unexplained, 0) << seed;
    EXPECT_LT(st.mean_pos(), 0.004) << seed;
    EXPECT_LT(st.max_pos, 0.015) << seed;
    EXPECT_LT(st.max_head, DegToRad(0.25)) << seed;
  }
}

TEST(TrackingSimTest, TheSBendsBentScanIsSolvedWithTheModelsYawAcceleration) {
  // In the S-bend the yaw rate runs from -1.4 to 1.4 rad/s at 4.7 rad/s^2; the
  // de-skew twist (no acceleration) lags it by 0.47 rad/s, so one scan fits
  // its 6 matches at rms 30-60 mm, no constant rate tried unbends it, and it
  // was fused with the prediction. Measured (seeds 4, 9, 10): heading max
  // 0.202 / 0.170 / 0.167 deg and max 8.3 / 9.7 / 11.6 mm; before,
  // 0.448 / 0.558 / 0.529 deg and 16.8 / 25.2 / 23.5 mm. Margins: 0.25 deg
  // (1.2x) and the 15 mm.
  for (uint64_t seed : {4, 9, 10}) {
    const TrackStats st = Drive("turn_ramps", seed, false);
    EXPECT_EQ(st.false_confidence, 0) << seed;
    EXPECT_LT(st.max_pos, 0.015) << seed;
    EXPECT_LT(st.max_head, DegToRad(0.25)) << seed;
  }
}

TEST(TrackingSimTest, UTurnSurveyWithoutOdometry) {
  // Measured (seed 1): 0 status 4/5, max 10.1 mm, heading max 0.161 deg. Margins: 15 mm and 0.3 deg (the issue's).
  const TrackStats st = Drive("uturn_survey", 1, false);
  EXPECT_EQ(st.lost_after_lock, 0);
  EXPECT_EQ(st.false_confidence, 0);
  EXPECT_LT(st.max_pos, 0.015);
  EXPECT_LT(st.max_head, DegToRad(0.3));
}

TEST(TrackingSimTest, CorridorExitKeepsConfidenceHonest) {
  // Measured (seed 1): 98.4 % LiDAR only (96.6 % before the window of scans,
  // 88.0 % before the initialization hypotheses' twist; 97.6 % the worst of
  // seeds 1-3), 98.4 % with odometry; false confidence 0 both (seeds 1-3;
  // before init.max_tentative_sigma seed 3 had one fix 119 mm off). The
  // LiDAR-only bound is the 95 %; lock after the blind stretches 0.10 s
  // (0.45 / 0.80 s before the window, 1.77 / 3.45 s before the twist), bound 1.1 s.
  const TrackStats lidar = Drive("corridor_exit", 1, false);
  EXPECT_EQ(lidar.false_confidence, 0);
  EXPECT_EQ(lidar.unexplained, 0);
  EXPECT_GE(lidar.share(), 0.95);
  ASSERT_EQ(lidar.relock.size(), 2u);
  for (double t : lidar.relock) EXPECT_LT(t, 1.1);
  const TrackStats odom = Drive("corridor_exit", 1, true);
  EXPECT_EQ(odom.false_confidence, 0);
  EXPECT_GT(odom.share(), 0.94);
  const TrackStats seed3 = Drive("corridor_exit", 3, false);
  EXPECT_EQ(seed3.false_confidence, 0);
  EXPECT_GE(seed3.share(), 0.95);
}

TEST(TrackingSimTest, BackingOutOfTheRecoveryCorridorRelocksFromAWindowOfScans) {
  // Backing out at 2 m/s after a blind stretch, the 4 reflectors seen first
  // lie at 15-16.5 m, one beam each, on both sides of the scan's seam: no
  // single scan is certain enough. Measured (seed 1): locks 0.10-0.20 s after
  // the first scan with 3 in view (median 0.15), max error 47 mm; 1.60 s
  // without the window (its own twist, then 7 reflectors in view). Bounds:
  // the 0.25 s; without the window, over 1 s.
  // After the lock the weak scans join the window: no scan with 3 or more in
  // view is left unlocalized within 0.5 s of a lock (14 when they were fused
  // alone).
  const TrackStats st = Drive("recovery", 1, false);
  EXPECT_EQ(st.false_confidence, 0);
  EXPECT_LT(st.max_pos, 0.06);
  ASSERT_EQ(st.relock.size(), 10u);
  for (double t : st.relock) EXPECT_LE(t, 0.25 + 1e-6);
  EXPECT_LE(st.flicker, 3);
  LocalizerOptions off;
  off.tracking.window_scans = 0;
  const TrackStats before = Drive("recovery", 1, false, off);
  EXPECT_EQ(before.false_confidence, 0);
  ASSERT_EQ(before.relock.size(), 10u);
  for (double t : before.relock) EXPECT_GT(t, 1.0);
}

TEST(TrackingSimTest, AmbiguousScansJoinTheWindowAndTheWindowFollowsTheLock) {
  // Back in view, the first scans of recovery seed 4 are ambiguous between
  // positions one 3 m pitch apart; held, they join the window once a chain of
  // hypotheses starts, and after the window's fix the weak scans join it too
  // instead of flickering to status 4. Measured (seeds 4, 5, 6): lock max
  // 0.20 / 0.20 / 0.25 s (before: 0.30 / 0.25 / 0.25), scans with 3 or more in
  // view not localized within 0.5 s after a lock 0 / 0 / 0 (14 / 11 / 8),
  // localized with 3 or more in view 99.0 % each (98.2-98.3 %), false
  // confidence 0. Bounds: the 0.25 s; 2 flickers; 98.5 %.
  for (uint64_t seed : {4, 5, 6}) {
    const TrackStats st = Drive("recovery", seed, false);
    EXPECT_EQ(st.false_confidence, 0) << seed;
    ASSERT_EQ(st.relock.size(), 10u) << seed;
    for (double t : st.relock) EXPECT_LE(t, 0.25 + 1e-6) << seed;
    EXPECT_LE(st.flicker, 2) << seed;
    EXPECT_GE(st.share(), 0.985) << seed;
  }
}

TEST(TrackingSimTest, WithOdometryTheRecoveryCorridorRelocksFromDeadReckoning) {
  // Back out of the corridor after 9.6 s blind: the odometry's dead-reckoned
  // pose is 40 mm off, its drift model says 0.35 m per axis, and the 3-5
  // reflectors at 8-15 m are fused with it. Measured (seed 1): every lock
  // 0.10 s after the first scan with 3 in view; 1.60 s when it was not used
  // (global initialization refused them as weak or ambiguous; without dead
  // reckoning the window of scans locks in 0.10 s as well). Margin: the
  // issue's 0.25 s.
  const TrackStats st = Drive("recovery", 1, true);
  EXPECT_EQ(st.false_confidence, 0);
  ASSERT_EQ(st.relock.size(), 10u);
  for (double t : st.relock) EXPECT_LT(t, 0.25);
  LocalizerOptions off;
  off.tracking.dead_reckoning_max_sigma = 0.0;
  off.tracking.window_scans = 0;  // the LiDAR-only re-acquisition, which would lock in 0.10 s too
  const TrackStats before = Drive("recovery", 1, true, off);
  ASSERT_EQ(before.relock.size(), 10u);
  for (double t : before.relock) EXPECT_GT(t, 1.0);
}

}  // namespace
}  // namespace reflo
