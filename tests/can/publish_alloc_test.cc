// CanOutput::Publish must not allocate in steady state (it runs once per scan
// in the live loop). Counts global operator new calls around Publish.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "reflo/can/can_output.h"
#include "count_allocations.h"
#include "test_util.h"


namespace reflo::can {
namespace {

TEST(PublishAllocationTest, CounterSeesAllocations) {
  const long before = g_allocations.load();
  auto p = std::make_unique<std::vector<int>>(100);
  EXPECT_GE(g_allocations.load() - before, 2);  // the vector object and its buffer
}

TEST(PublishAllocationTest, SteadyStateIsAllocationFree) {
  CanOutputOptions o;
  o.candump_path = testing::TempDir("alloc") + "/alloc.log";
  o.extensions.quality.enabled = o.extensions.velocity.enabled = true;
  o.extensions.covariance.enabled = o.extensions.timestamp.enabled = true;
  std::vector<std::unique_ptr<CanSink>> sinks;
  sinks.push_back(std::make_unique<MemorySink>(4096));
  auto out = CanOutput::CreateWithSinks(o, std::move(sinks));
  ASSERT_TRUE(out.ok()) << out.status().message();
  LocalizationResult r;
  r.status = NavStatus::kGood;
  r.has_covariance = true;
  r.covariance = Eigen::Matrix3d::Identity() * 1e-6;
  for (int k = 0; k < 10; ++k) {  // warm-up
    r.stamp = 1700000000.0 + 0.05 * k;
    (*out)->Publish(r);
  }
  const long before = g_allocations.load();
  for (int k = 10; k < 500; ++k) {
    r.stamp = 1700000000.0 + 0.05 * k;
    r.T_map_vehicle = Pose2(0.01 * k, -0.02 * k, 0.003 * k);
    (*out)->Publish(r);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  ASSERT_TRUE((*out)->Close().ok());
}

TEST(PublishAllocationTest, CandumpSinkIsAllocationFree) {
  CanOutputOptions o;
  o.candump_path = testing::TempDir("alloc") + "/alloc2.log";
  o.candump_flush_every_frames = 7;
  auto out = CanOutput::Create(o);
  ASSERT_TRUE(out.ok()) << out.status().message();
  LocalizationResult r;
  r.status = NavStatus::kExcellent;
  for (int k = 0; k < 10; ++k) (*out)->Publish(r);
  const long before = g_allocations.load();
  for (int k = 0; k < 500; ++k) {
    r.stamp = 0.05 * k;
    (*out)->Publish(r);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  ASSERT_TRUE((*out)->Close().ok());
}

}  // namespace
}  // namespace reflo::can
