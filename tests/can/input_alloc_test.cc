// InputApplier::PollAndApply runs before every scan in `reflo run`: with
// frames waiting it must not allocate. Counts global operator new calls.
#include <gtest/gtest.h>
#include <linux/can.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <new>

#include "reflo/can/can_output.h"
#include "reflo/can/input_applier.h"
#include "reflo/can/socketcan_sink.h"
#include "reflo/core/localizer.h"
#include "socketpair_bus.h"
#include "count_allocations.h"


namespace reflo::can {
namespace {

class CountingLocalizer : public Localizer {
 public:
  const LocalizationResult& Process(const Scan&) override { return result_; }
  void AddOdometry(const OdomSample&) override { ++odometry; }
  void SetPose(const Pose2&, double) override { ++set_pose; }
  void RequestReinitialization() override { ++reinit; }
  int odometry = 0, set_pose = 0, reinit = 0;

 private:
  LocalizationResult result_;
};

TEST(InputAllocationTest, CounterSeesAllocations) {
  const long before = g_allocations.load();
  auto p = std::make_unique<std::vector<int>>(100);
  EXPECT_GE(g_allocations.load() - before, 2);  // the vector object and its buffer
}

TEST(InputAllocationTest, PollAndApplyIsAllocationFree) {
  testing::SocketpairBus bus;
  ASSERT_TRUE(bus.Open());
  InputApplier applier;
  CountingLocalizer localizer;
  auto write = [&](const CanFrame& f) { return bus.Write(f); };
  bool clamped = false;
  long allocations = 0;
  for (int scan = 0; scan < 200; ++scan) {
    // Per scan: a few odometry samples, now and then a set pose / re-init / a bad frame.
    for (int k = 0; k < 3; ++k) ASSERT_TRUE(write(EncodeOdometryFrame(0x25A, 0.01 * k, 0.0, &clamped)));
    if (scan % 50 == 7) {
      ASSERT_TRUE(write(EncodeSetPoseFrame(0x258, Pose2(1.0, 2.0, 0.3), &clamped)));
    }
    if (scan % 50 == 9) {
      ASSERT_TRUE(write(EncodeCommandFrame(0x259, kCommandReinitialize)));
    }
    if (scan % 10 == 3) {
      ASSERT_TRUE(write(EncodeCommandFrame(0x300, 1)));
    }
    // Before the first "scan" the clock is unknown: the held path too.
    const double stamp = scan < 10 ? std::nan("") : 100.0 + 0.05 * scan;
    const long before = g_allocations.load();
    applier.PollAndApply(bus.output(), stamp, &localizer);
    allocations += g_allocations.load() - before;
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(localizer.odometry, 3 * 190);  // the first 10 polls had no clock
  // Scan 7's set pose was held and superseded by scan 9's re-init (applied at scan 10).
  EXPECT_EQ(localizer.set_pose, 3);
  EXPECT_EQ(localizer.reinit, 4);
}

}  // namespace
}  // namespace reflo::can
