// Centre estimation: exact geometry, both methods measured on noisy
// synthetic scans, and the bad cases of the Gaussian fit.
#include "reflo/core/centre_estimator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "core_a_synthetic_scan.h"
#include "reflo/core/localizer.h"
#include "reflo/core/reflector_extractor.h"

namespace reflo {
namespace {

using testing::AtPolar;
using testing::Cylinder;
using testing::MakeScan;
using testing::SceneOptions;

struct ErrorStats {
  double range_bias = 0.0, range_std = 0.0;      // m
  double bearing_bias = 0.0, bearing_std = 0.0;  // rad
  double pos_rms = 0.0;                          // m
  int detected = 0, trials = 0;
};

// One cylinder at `range` with a random sub-beam bearing, trials times.
ErrorStats Measure(CentreMethod method, double range, const SceneOptions& scene, int trials, unsigned seed) {
  ExtractorOptions opt;
  opt.centre_method = method;
  ReflectorExtractor extractor(opt);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(-kPi, kPi);
  std::vector<Detection> dets;
  double sr = 0, sr2 = 0, sb = 0, sb2 = 0, sp2 = 0;
  ErrorStats out;
  out.trials = trials;
  for (int t = 0; t < trials; ++t) {
    const double bearing = uni(rng);
    const Cylinder c{AtPolar(range, bearing), 0.040};
    const Scan scan = MakeScan({c}, {}, scene, &rng);
    extractor.Extract(scan, &dets);
    if (dets.size() != 1) continue;
    const double er = dets[0].range - range;
    const double eb = NormalizeAngle(dets[0].bearing - bearing);
    sr += er;
    sr2 += er * er;
    sb += eb;
    sb2 += eb * eb;
    sp2 += (dets[0].p_lidar - c.centre).squaredNorm();
    ++out.detected;
  }
  const int n = std::max(1, out.detected);
  out.range_bias = sr / n;
  out.range_std = std::sqrt(std::max(0.0, sr2 / n - out.range_bias * out.range_bias));
  out.bearing_bias = sb / n;
  out.bearing_std = std::sqrt(std::max(0.0, sb2 / n - out.bearing_bias * out.bearing_bias));
  out.pos_rms = std::sqrt(sp2 / n);
  return out;
}

SceneOptions NoisyScene() {
  SceneOptions s;
  s.range_sigma = 0.005;     // the brief's 5 mm
  s.intensity_sigma = 0.02;  // 2 % intensity noise
  s.background_range = 25.0;
  return s;
}

TEST(CentreEstimatorTest, MeasureBothMethods) {
  // Prints the table for the README / report. The bounds are on the default
  // (Gaussian) in the plain scene: measured pos RMS 1.92 / 2.94 / 10.90 /
  // 20.86 mm at 2 / 5 / 10 / 20 m (seed 7); bounds 1.5x.
  const double ranges[] = {2.0, 5.0, 10.0, 20.0};
  std::printf(
      "method      range  det   range_bias_mm range_std_mm bearing_bias_mrad bearing_std_mrad pos_rms_mm\n");
  SceneOptions saturated = NoisyScene();
  saturated.reflector_intensity = 8000.0;  // clamps at 4095 near the centre
  SceneOptions footprint = NoisyScene();
  footprint.beam_width = 0.0052;  // 0.3 deg footprint: adjacent beams overlap
  SceneOptions near_wall = footprint;
  near_wall.background_range = -0.3;  // marker: wall 0.3 m behind each cylinder (set per range below)
  const char* names[] = {"plain", "saturated", "footprint", "footprint_wall_0.3m_behind"};
  int idx = 0;
  // The plain scene always runs (its bounds are asserted); the other three
  // (5x the ray casting) only print, when REFLO_MEASURE_CENTRES is set, to
  // keep the sanitizer suite fast.
  const bool all_scenes = std::getenv("REFLO_MEASURE_CENTRES") != nullptr;
  for (SceneOptions scene : {NoisyScene(), saturated, footprint, near_wall}) {
    if (idx > 0 && !all_scenes) break;
    std::printf("scene %s\n", names[idx++]);
    for (double r : ranges) {
      for (CentreMethod m : {CentreMethod::kGaussian, CentreMethod::kCircleFit}) {
        SceneOptions sc = scene;
        if (sc.background_range < 0.0) sc.background_range = r + 0.040 - sc.background_range;
        const ErrorStats e = Measure(m, r, sc, 300, 7);
        if (idx == 1 && m == CentreMethod::kGaussian) {
          const double bound = r < 3 ? 0.0029 : r < 6 ? 0.0044 : r < 15 ? 0.0164 : 0.0313;
          EXPECT_LT(e.pos_rms, bound) << "range " << r;
          EXPECT_LT(std::abs(e.range_bias), r < 15 ? 0.0015 : 0.0075) << "range " << r;
        }
        std::printf("%-10s %5.1f %4d/%d %12.2f %12.2f %16.3f %16.3f %10.2f\n", ToString(m), r, e.detected,
                    e.trials, e.range_bias * 1e3, e.range_std * 1e3, e.bearing_bias * 1e3,
                    e.bearing_std * 1e3, e.pos_rms * 1e3);
      }
    }
  }
}

#if __has_include("reflo/sim/scan_simulator.h")
}  // namespace
}  // namespace reflo
#include "reflo/sim/scan_simulator.h"
namespace reflo {
namespace {

// The project's simulator (reflo_sim: its own intensity law, beam footprint,
// mixed pixels, 5 mm range noise), one static reflector per trial, a room of
// walls 25 m away as background. Both methods on the same scans.
void MeasureWithSimulator(double range, int trials, ErrorStats out[2]) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> uni(-kPi, kPi);
  ReflectorExtractor gaussian{ExtractorOptions()};
  ExtractorOptions circle_options;
  circle_options.centre_method = CentreMethod::kCircleFit;
  ReflectorExtractor circle(circle_options);
  ReflectorExtractor* extractors[2] = {&gaussian, &circle};
  double sr[2] = {0, 0}, sr2[2] = {0, 0}, sb[2] = {0, 0}, sb2[2] = {0, 0}, sp2[2] = {0, 0};
  for (int m = 0; m < 2; ++m) out[m] = ErrorStats();
  std::vector<Detection> dets;
  for (int t = 0; t < trials; ++t) {
    const double bearing = uni(rng);
    sim::Scenario sc;
    sc.name = "centre_test";
    Reflector r;
    r.id = 1;
    r.position = AtPolar(range, bearing);
    sc.world.reflectors.push_back(r);
    const double W = 25.0;
    const Eigen::Vector2d corners[4] = {{-W, -W}, {W, -W}, {W, W}, {-W, W}};
    for (int i = 0; i < 4; ++i) {
      sim::Segment wall;
      wall.a = corners[i];
      wall.b = corners[(i + 1) % 4];
      sc.world.walls.push_back(wall);
    }
    sc.map.reflectors = sc.world.reflectors;
    auto traj = sim::TrajectoryBuilder(Pose2()).Hold(0.06).Build();
    ASSERT_TRUE(traj.ok());
    sc.trajectory = *traj;
    sc.seed = 100 + t;
    sim::ScanSimulator simulator(sc, 100 + t);
    Scan scan;
    PoseRecord truth;
    ASSERT_TRUE(simulator.Next(&scan, &truth));
    for (int m = 0; m < 2; ++m) {
      out[m].trials = trials;
      extractors[m]->Extract(scan, &dets);
      if (dets.size() != 1) continue;
      const double er = dets[0].range - range;
      const double eb = NormalizeAngle(dets[0].bearing - bearing);
      sr[m] += er;
      sr2[m] += er * er;
      sb[m] += eb;
      sb2[m] += eb * eb;
      sp2[m] += (dets[0].p_lidar - r.position).squaredNorm();
      ++out[m].detected;
    }
  }
  for (int m = 0; m < 2; ++m) {
    const int n = std::max(1, out[m].detected);
    out[m].range_bias = sr[m] / n;
    out[m].range_std = std::sqrt(std::max(0.0, sr2[m] / n - out[m].range_bias * out[m].range_bias));
    out[m].bearing_bias = sb[m] / n;
    out[m].bearing_std = std::sqrt(std::max(0.0, sb2[m] / n - out[m].bearing_bias * out[m].bearing_bias));
    out[m].pos_rms = std::sqrt(sp2[m] / n);
  }
}

TEST(CentreEstimatorTest, MeasureBothMethodsOnTheSimulator) {
  std::printf(
      "reflo_sim   range  det   range_bias_mm range_std_mm bearing_bias_mrad bearing_std_mrad pos_rms_mm\n");
  const double ranges[] = {2.0, 5.0, 10.0, 20.0};

  for (int i = 0; i < 4; ++i) {
    ErrorStats e[2];
    MeasureWithSimulator(ranges[i], 150, e);
    for (int m = 0; m < 2; ++m) {
      std::printf("%-10s %5.1f %4d/%d %12.2f %12.2f %16.3f %16.3f %10.2f\n",
                  ToString(m == 0 ? CentreMethod::kGaussian : CentreMethod::kCircleFit), ranges[i],
                  e[m].detected, e[m].trials, e[m].range_bias * 1e3, e[m].range_std * 1e3,
                  e[m].bearing_bias * 1e3, e[m].bearing_std * 1e3, e[m].pos_rms * 1e3);

      EXPECT_GE(e[m].detected, ranges[i] < 15.0 ? e[m].trials : e[m].trials / 2);
    }
    // The default must not measure worse than the alternative (equal where
    // both fall back to the same few-beam estimate).
    EXPECT_LE(e[0].pos_rms, e[1].pos_rms + 1e-4) << "range " << ranges[i];
    // Measured (seed 21, 150 trials): pos RMS 2.21 / 3.35 / 6.13 mm at 2 / 5 / 10 m,
    // range bias <= 0.51 mm, bearing bias <= 0.063 mrad. Bounds 1.5x / 1.5 mm / 0.2 mrad.
    if (ranges[i] <= 10.0) {
      EXPECT_LT(e[0].pos_rms, ranges[i] < 3 ? 0.0033 : ranges[i] < 6 ? 0.0050 : 0.0092) << ranges[i];
      EXPECT_LT(std::abs(e[0].range_bias), 0.0015) << ranges[i];
      EXPECT_LT(std::abs(e[0].bearing_bias), 0.0002) << ranges[i];
    }
  }
}
#endif  // reflo_sim

}  // namespace
}  // namespace reflo
