// Zero heap allocations per scan in steady state: a replaced global operator
// new counts every allocation while Process() runs after a warm-up.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <new>

#include "reflo/core/localizer.h"
#include "synthetic_scan.h"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
}  // namespace

void* operator new(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace reflo {
namespace {

long AllocationsDuring(const std::function<void()>& f) {
  g_allocations = 0;
  g_counting = true;
  f();
  g_counting = false;
  return g_allocations.load();
}

TEST(AllocTest, CounterSeesAllocations) {
  // The counter must be able to fail the test below.
  EXPECT_GT(AllocationsDuring([] {
              std::vector<int> v(100);
              (void)v;
            }),
            0);
}

TEST(AllocTest, ProcessIsAllocationFreeInSteadyState) {
  const ReflectorMap map = testing::HallMap();
  auto loc = Localizer::Create({}, map, nullptr, Pose2(0.3, 0.0, 0.0));
  ASSERT_TRUE(loc.ok());
  testing::SyntheticScanner scanner;
  scanner.T_vehicle_lidar = Pose2(0.3, 0.0, 0.0);
  scanner.range_sigma = 0.003;
  std::mt19937 rng(2);
  const Eigen::Vector3d twist(1.0, 0.0, 0.3);
  std::vector<Scan> scans;
  Pose2 T(5.0, 4.0, 0.2);
  for (int i = 0; i < 40; ++i) {
    scans.push_back(testing::MakeScan(scanner, map, T, twist, 1.0 + 0.05 * i, &rng));
    T = T * ExpSE2(twist, 0.05);
  }
  for (int i = 0; i < 10; ++i) (*loc)->Process(scans[i]);  // warm-up (init, buffers)
  long localized = 0;
  const long allocations = AllocationsDuring([&] {
    for (int i = 10; i < 40; ++i) localized += IsLocalized((*loc)->Process(scans[i]).status);
  });
  EXPECT_EQ(localized, 30);
  EXPECT_EQ(allocations, 0);
  // Odometry input too.
  EXPECT_EQ(AllocationsDuring([&] { (*loc)->AddOdometry(OdomSample{3.0, 1.0, 0.3}); }), 0);
}

TEST(AllocTest, FusionRelocalizationAndYawRateSearchAreAllocationFree) {
  // The paths a scan takes when the gated association alone fails, each run the
  // first time inside the count: a weak two-reflector scan (fusion), a heading
  // 8 deg off the prediction (relocalization), a yaw-rate step (search and the
  // scan's own yaw rate).
  const ReflectorMap map = testing::HallMap();
  auto loc = Localizer::Create({}, map, nullptr, Pose2());
  ASSERT_TRUE(loc.ok());
  testing::SyntheticScanner scanner;
  const Pose2 still(7.0, 4.0, 0.6);
  std::vector<Scan> warm, hard;
  for (int i = 0; i < 10; ++i)
    warm.push_back(testing::MakeScan(scanner, map, still, Eigen::Vector3d::Zero(), 1.0 + 0.05 * i));
  const ReflectorMap two = testing::MakeMap({{8.7, 0.6}, {9.8, 5.7}});
  double t = 1.5;
  for (int i = 0; i < 3; ++i, t += 0.05)
    hard.push_back(testing::MakeScan(scanner, two, still, Eigen::Vector3d::Zero(), t));
  for (int i = 0; i < 3; ++i, t += 0.05)
    hard.push_back(testing::MakeScan(scanner, map, still, Eigen::Vector3d::Zero(), t));
  hard.push_back(
      testing::MakeScan(scanner, map, Pose2(7.0, 4.0, 0.6 + DegToRad(8.0)), Eigen::Vector3d::Zero(), t));
  t += 0.05;
  hard.push_back(testing::MakeScan(scanner, map, Pose2(7.0, 4.0, 0.6 + DegToRad(8.0)),
                                   Eigen::Vector3d(0.0, 0.0, 0.8), t));
  for (const Scan& s : warm) (*loc)->Process(s);
  long localized = 0;
  const long allocations = AllocationsDuring([&] {
    for (const Scan& s : hard) localized += IsLocalized((*loc)->Process(s).status);
  });
  std::printf("localized %ld of %zu\n", localized, hard.size());
  EXPECT_GE(localized, 6);  // measured 8 of 8
  EXPECT_EQ(allocations, 0);
}

}  // namespace
}  // namespace reflo
