// Zero heap allocations per scan in steady state: a replaced global operator
// new counts every allocation while Process() runs after a warm-up.
#include <atomic>
#include <functional>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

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
  EXPECT_GT(AllocationsDuring([] { std::vector<int> v(100); (void)v; }), 0);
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

}  // namespace
}  // namespace reflo
