// Shared helpers of the live tests: a synthetic scan source and polling.
#ifndef REFLO_TESTS_LIVE_LIVE_TEST_UTIL_H_
#define REFLO_TESTS_LIVE_LIVE_TEST_UTIL_H_

#include <chrono>
#include <cmath>
#include <functional>
#include <thread>

#include "reflo/core/pose2.h"
#include "reflo/core/types.h"
#include "reflo/live/fake_r2000.h"
#include "reflo/live/net.h"
#include "reflo/live/scan_assembler.h"

namespace reflo::live::testing {

// Scan j: 1440 beams from -pi, 20 Hz, range 2 m + 1 mm per beam index modulo
// 1000 + j mm, every 13th beam no return, amplitude 200 + k.
inline Scan SyntheticScan(int j) {
  Scan s;
  s.stamp = 1000.0 + 0.05 * j;
  s.angle_min = -kPi;
  s.angle_increment = 2.0 * kPi / 1440.0;
  s.time_increment = 1.0 / 28800.0;
  s.ranges.resize(1440);
  s.intensities.resize(1440);
  for (int k = 0; k < 1440; ++k) {
    s.ranges[k] = k % 13 == 0 ? 0.0 : 2.0 + ((k + j) % 1000) * 0.001;
    s.intensities[k] = k % 13 == 0 ? 0.0 : 200 + k;
  }
  return s;
}

// A source of `count` synthetic scans (count < 0: endless).
inline ScanSource SyntheticSource(int count) {
  auto j = std::make_shared<int>(0);
  return [j, count](Scan* s) -> Status {
    if (count >= 0 && *j >= count) return Status::EndOfData();
    *s = SyntheticScan((*j)++);
    return Status::Ok();
  };
}

// Scan j as the driver delivers it now: complete, 20 Hz, received now, with
// the scanner clock's "now" at its end time.
inline AssembledScan DeliveredNow(int j, uint32_t flags = 0) {
  AssembledScan a;
  a.scan = SyntheticScan(j);
  a.num_points_scan = a.scan.size();
  a.points_received = a.scan.size();
  a.scan_frequency_hz = 20.0;
  a.status_flags = flags;
  a.host_rx_mono = MonoNow();
  a.host_minus_scanner = WallNow() - a.scan.EndTime();
  return a;
}

// Polls `done` every 5 ms until true or timeout_s; returns its last value.
inline bool WaitFor(const std::function<bool()>& done, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return done();
}

}  // namespace reflo::live::testing

#endif  // REFLO_TESTS_LIVE_LIVE_TEST_UTIL_H_
