// The harder scanner: dropped revolutions, spin-rate error, reflector blooming
// over several beams. Each is off by default (the cmp of older scenarios'
// files is in the commit that added them); these tests switch them on.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "reflo/sim/scan_simulator.h"

namespace reflo::sim {
namespace {

// A static or moving scanner in front of a wall at x = wall_x, with an
// optional cylinder; exact ranges and intensities unless noise is asked for.
Scenario Scene(double seconds, double v, double wall_x, bool cylinder, double cyl_x = 8.0) {
  Scenario s;
  s.name = "realism";
  Segment w;
  w.a = Eigen::Vector2d(wall_x, -40.0);
  w.b = Eigen::Vector2d(wall_x, 40.0);
  s.world.walls.push_back(w);
  if (cylinder) {
    Reflector r;
    r.id = 1;
    r.position = Eigen::Vector2d(cyl_x, 0.011);  // off the beam axis: the edges fall between beams
    s.world.reflectors.push_back(r);
  }
  s.map.reflectors = s.world.reflectors;
  s.scanner.range_sigma = 0.0;
  s.scanner.intensity_rel_sigma = 0.0;
  s.start_stamp = 0.0;  // exact beam times
  auto t = SegmentTrajectory::Create(Pose2(), {{seconds, v, v, 0.0, 0.0}});
  EXPECT_TRUE(t.ok());
  s.trajectory = *t;
  return s;
}

// Stamps of every emitted scan.
std::vector<double> Stamps(const Scenario& s, uint64_t seed, int* dropped) {
  ScanSimulator sim(s, seed);
  Scan scan;
  PoseRecord truth;
  std::vector<double> stamps;
  while (sim.Next(&scan, &truth)) stamps.push_back(scan.stamp);
  *dropped = sim.scans_dropped();
  EXPECT_EQ(sim.scans_done(), static_cast<int>(stamps.size()));
  return stamps;
}

TEST(ScannerRealismTest, DropsMatchTheProbabilityAndLeaveGapsOfWholePeriods) {
  Scenario s = Scene(500.0, 0.0, 10.0, false);
  s.scanner.beams = 90;  // fast: only the drop pattern matters here
  s.scanner.drop_probability = 0.01;
  const int revolutions = ScanCount(s);
  ASSERT_EQ(revolutions, 10000);
  int dropped = 0;
  const std::vector<double> stamps = Stamps(s, 7, &dropped);
  EXPECT_EQ(static_cast<int>(stamps.size()) + dropped, revolutions);
  RecordProperty("dropped", dropped);
  // Binomial(10000, 0.01): mean 100, sd 9.95; bounds at 4.5 sd. Measured (seed 7): 93.
  EXPECT_GT(dropped, 55);
  EXPECT_LT(dropped, 145);
  // A dropped revolution leaves a gap of one more period; nothing else moves.
  int missing = 0;
  for (size_t i = 1; i < stamps.size(); ++i) {
    const double periods = (stamps[i] - stamps[i - 1]) / 0.05;
    EXPECT_NEAR(periods, std::round(periods), 1e-6);
    missing += static_cast<int>(std::round(periods)) - 1;
  }
  missing += static_cast<int>(std::round(stamps.front() / 0.05));
  missing += revolutions - 1 - static_cast<int>(std::round(stamps.back() / 0.05));
  EXPECT_EQ(missing, dropped);
}

TEST(ScannerRealismTest, BurstsDropTwoToMaxRevolutions) {
  Scenario s = Scene(500.0, 0.0, 10.0, false);
  s.scanner.beams = 90;
  s.scanner.drop_probability = 0.01;
  s.scanner.drop_burst_probability = 0.5;
  s.scanner.drop_burst_max = 3;
  int dropped = 0;
  const std::vector<double> stamps = Stamps(s, 11, &dropped);
  int events = 0, bursts = 0, threes = 0, longest = 0;
  for (size_t i = 1; i < stamps.size(); ++i) {
    const int gap = static_cast<int>(std::round((stamps[i] - stamps[i - 1]) / 0.05)) - 1;
    if (gap == 0) continue;
    ++events;
    bursts += gap >= 2;
    threes += gap == 3;
    longest = std::max(longest, gap);
  }
  // Drops start at about 1 % of ~9830 revolutions: ~98 events (sd ~10); half
  // of them bursts (sd ~5 given the events), bursts of 2 and 3 alike. Bounds
  // at about 4.5 sd. A drop may start right after another ends (1 % of
  // events), which merges two events into one longer gap: hence <= 6.
  // Measured (seed 11): 94 events, 36 bursts, 148 revolutions dropped (over
  // 5 x 100,000 revolutions the burst share is 0.48-0.52, the mean length
  // 1.75-1.78).
  RecordProperty("events", events);
  RecordProperty("bursts", bursts);
  RecordProperty("dropped", dropped);
  EXPECT_GT(events, 53);
  EXPECT_LT(events, 143);
  EXPECT_NEAR(static_cast<double>(bursts) / events, 0.5, 0.25);
  EXPECT_GT(threes, 5);
  EXPECT_LE(longest, 6);
  // Mean length per event: 0.5 * 1 + 0.5 * 2.5 = 1.75 revolutions.
  EXPECT_NEAR(static_cast<double>(dropped) / events, 1.75, 0.35);
}

TEST(ScannerRealismTest, DropsAreSeededAndDeterministic) {
  Scenario s = Scene(50.0, 0.0, 10.0, false);
  s.scanner.beams = 90;
  s.scanner.drop_probability = 0.05;
  int d1 = 0, d2 = 0, d3 = 0;
  const std::vector<double> a = Stamps(s, 5, &d1), b = Stamps(s, 5, &d2), c = Stamps(s, 6, &d3);
  EXPECT_EQ(a, b);
  EXPECT_EQ(d1, d2);
  EXPECT_GT(d1, 0);
  EXPECT_NE(a, c);
}

TEST(ScannerRealismTest, RateErrorStampsStepByTheTruePeriodWhileTheScanReportsTheNominalIncrement) {
  const double v = 2.0;  // m/s towards the wall
  Scenario s = Scene(2.0, v, 20.0, false);
  s.scanner.rate_error = 3e-4;
  const double true_rate = 20.0 * (1.0 + 3e-4);
  const double true_ti = 1.0 / (true_rate * 1440.0), nominal_ti = 1.0 / (20.0 * 1440.0);
  EXPECT_EQ(ScanCount(s), static_cast<int>(std::floor((2.0 - 1439.0 * true_ti) * true_rate + 1e-9)) + 1);
  ScanSimulator sim(s, 1);
  Scan scan;
  PoseRecord truth;
  int n = 0;
  double previous = 0.0;
  while (sim.Next(&scan, &truth)) {
    EXPECT_DOUBLE_EQ(scan.time_increment, nominal_ti);
    EXPECT_NEAR(scan.stamp, n / true_rate, 1e-12);
    if (n > 0) {
      EXPECT_NEAR(scan.stamp - previous, 1.0 / true_rate, 1e-12);
    }
    previous = scan.stamp;
    // Truth at the TRUE last-beam time, 15 us before the nominal EndTime().
    EXPECT_NEAR(truth.stamp, scan.stamp + 1439.0 * true_ti, 1e-12);
    EXPECT_NEAR(scan.EndTime() - truth.stamp, 1439.0 * (nominal_ti - true_ti), 1e-12);
    EXPECT_NEAR(truth.T_map_vehicle.x, v * truth.stamp, 1e-9);
    // Beams are cast at their true times: beam 820 (angle +25 deg) sees the
    // wall from where the vehicle was at stamp + 820 * true_ti. The nominal
    // time would put it v * 820 * 1.04e-8 s = 17 um nearer.
    const int k = 820;
    const double range_true = (20.0 - v * (scan.stamp + k * true_ti)) / std::cos(scan.BeamAngle(k));
    EXPECT_NEAR(scan.ranges[k], range_true, 1e-9);
    ++n;
  }
  EXPECT_EQ(n, ScanCount(s));
}

// Beams around the cylinder whose range lies strictly between the cylinder's
// front and the wall behind it, with an intensity between the wall's and the
// cylinder's peak: the blended edge beams.
int IntermediateBeams(const Scenario& s, int* left, int* right, double* peak) {
  ScanSimulator sim(s, 1);
  Scan scan;
  PoseRecord truth;
  EXPECT_TRUE(sim.Next(&scan, &truth));
  const int centre = 720;  // bearing 0
  *peak = 0.0;
  double wall_intensity = 0.0;
  for (int k = centre - 30; k <= centre + 30; ++k) *peak = std::max(*peak, scan.intensities[k]);
  wall_intensity = scan.intensities[centre - 30];
  const double front = s.world.reflectors[0].position.x() - 0.04;
  const double wall_x = s.world.walls[0].a.x();
  *left = *right = 0;
  for (int k = centre - 30; k <= centre + 30; ++k) {
    const double wall_range = wall_x / std::cos(scan.BeamAngle(k));
    const bool mid_range = scan.ranges[k] > front + 0.05 && scan.ranges[k] < wall_range - 0.05;
    const bool mid_intensity =
        scan.intensities[k] > 1.1 * wall_intensity && scan.intensities[k] < 0.8 * *peak;
    if (mid_range && mid_intensity) ++(k < centre ? *left : *right);
  }
  return *left + *right;
}

TEST(ScannerRealismTest, HaloBlendsACylinderEdgeOverSeveralBeams) {
  for (double range : {4.0, 8.0, 15.0}) {
    Scenario s = Scene(0.2, 0.0, range + 3.0, true, range);
    int left = 0, right = 0;
    double peak_core = 0.0, peak_halo = 0.0;
    IntermediateBeams(s, &left, &right, &peak_core);  // the core footprint only (the default)
    EXPECT_LE(left, 1) << range;
    EXPECT_LE(right, 1) << range;
    s.scanner.mixed_pixel_footprint_beams = 5.0;
    s.scanner.mixed_pixel_halo_energy = 0.2;
    IntermediateBeams(s, &left, &right, &peak_halo);
    // Measured (left / right): 2 / 3 at 4 m, 3 / 2 at 8 m, 2 / 3 at 15 m; without the halo 0-1.
    EXPECT_GE(left, 2) << range;
    EXPECT_GE(right, 2) << range;
    EXPECT_LE(left + right, 7) << range;
    // The cylinder's own (core-on) beams are not dimmed by the halo.
    EXPECT_EQ(peak_halo, peak_core) << range;
  }
}

TEST(ScannerRealismTest, HaloIsIgnoredWithMixedPixelsOff) {
  Scenario s = Scene(0.2, 0.0, 11.0, true, 8.0);
  s.scanner.mixed_pixels = MixedPixels::kOff;
  ScanSimulator a(s, 1);
  s.scanner.mixed_pixel_footprint_beams = 5.0;
  ScanSimulator b(s, 1);
  Scan sa, sb;
  PoseRecord t;
  ASSERT_TRUE(a.Next(&sa, &t));
  ASSERT_TRUE(b.Next(&sb, &t));
  EXPECT_EQ(sa.ranges, sb.ranges);
  EXPECT_EQ(sa.intensities, sb.intensities);
}

TEST(ScannerRealismTest, ValidateRejectsBadValues) {
  EXPECT_TRUE(ScannerModel().Validate().ok());
  auto bad = [](void (*set)(ScannerModel*)) {
    ScannerModel m;
    set(&m);
    return !m.Validate().ok();
  };
  EXPECT_TRUE(bad([](ScannerModel* m) { m->drop_probability = 1.0; }));
  EXPECT_TRUE(bad([](ScannerModel* m) { m->drop_probability = -0.1; }));
  EXPECT_TRUE(bad([](ScannerModel* m) { m->drop_burst_probability = 1.5; }));
  EXPECT_TRUE(bad([](ScannerModel* m) { m->drop_burst_max = 0; }));
  EXPECT_TRUE(bad([](ScannerModel* m) { m->rate_error = 0.05; }));
  EXPECT_TRUE(bad([](ScannerModel* m) { m->rate_error = NAN; }));
  EXPECT_TRUE(bad([](ScannerModel* m) { m->mixed_pixel_footprint_beams = -1.0; }));
  EXPECT_TRUE(bad([](ScannerModel* m) { m->mixed_pixel_halo_energy = 1.2; }));
}

}  // namespace
}  // namespace reflo::sim
