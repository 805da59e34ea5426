// LoopingSource (the fake scanner's --loop): the same scans again at every
// wrap, the stamps running on by one scan period across it; a log with a
// missing scan, a one-scan source, an empty one and failures; and the
// soak_eight lap, which is made to loop seamlessly.
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "live_test_util.h"
#include "reflo/live/loop_source.h"
#include "reflo/sim/scan_simulator.h"
#include "reflo/sim/scenario.h"

namespace reflo::live {
namespace {

// Opens a source of the given synthetic scans; counts the openings.
ScanSourceOpener OpenScans(std::vector<Scan> scans, int* opened) {
  auto shared = std::make_shared<std::vector<Scan>>(std::move(scans));
  return [shared, opened]() -> StatusOr<ScanSource> {
    ++*opened;
    auto next = std::make_shared<size_t>(0);
    return ScanSource([shared, next](Scan* s) {
      if (*next >= shared->size()) return Status::EndOfData();
      *s = (*shared)[(*next)++];
      return Status::Ok();
    });
  };
}

TEST(LoopSourceTest, PlaysTheSameScansAgainWithTheStampsRunningOn) {
  std::vector<Scan> pass;
  for (int j = 0; j < 5; ++j) pass.push_back(testing::SyntheticScan(j));  // stamps 1000.00 .. 1000.20
  int opened = 0;
  LoopingSource loop(OpenScans(pass, &opened));
  Scan s, prev;
  for (int i = 0; i < 13; ++i) {
    ASSERT_TRUE(loop.Next(&s).ok()) << i;
    const Scan& original = pass[i % 5];
    EXPECT_EQ(s.ranges, original.ranges) << i;
    EXPECT_EQ(s.intensities, original.intensities) << i;
    // Shifted by whole passes of 5 periods (the span 0.2 s plus one period).
    EXPECT_NEAR(s.stamp, original.stamp + 0.25 * (i / 5), 1e-9) << i;
    if (i > 0) {
      EXPECT_NEAR(s.stamp - prev.stamp, 0.05, 1e-9) << i;  // also across the wraps (i = 5, 10)
    }
    prev = s;
  }
  EXPECT_EQ(loop.laps(), 2u);
  EXPECT_EQ(opened, 3);
}

TEST(LoopSourceTest, AMissingScanDoesNotStretchThePeriod) {
  // A log with scan 2 missing: steps 0.05, 0.10, 0.05; the period is 0.05 s.
  std::vector<Scan> pass = {testing::SyntheticScan(0), testing::SyntheticScan(1), testing::SyntheticScan(3),
                            testing::SyntheticScan(4)};
  int opened = 0;
  LoopingSource loop(OpenScans(pass, &opened));
  Scan s;
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(loop.Next(&s).ok());
  const double last = s.stamp;
  ASSERT_TRUE(loop.Next(&s).ok());
  EXPECT_NEAR(s.stamp - last, 0.05, 1e-9);
  EXPECT_NEAR(s.stamp, pass[0].stamp + 0.25, 1e-9);
}

TEST(LoopSourceTest, AOneScanSourceStepsByTheScanDuration) {
  int opened = 0;
  LoopingSource loop(OpenScans({testing::SyntheticScan(0)}, &opened));
  Scan a, b, c;
  ASSERT_TRUE(loop.Next(&a).ok());
  ASSERT_TRUE(loop.Next(&b).ok());
  ASSERT_TRUE(loop.Next(&c).ok());
  const double duration = a.EndTime() - a.stamp;  // 1439 beams of 1/28800 s
  EXPECT_NEAR(duration, 1439.0 / 28800.0, 1e-12);
  EXPECT_NEAR(b.stamp - a.stamp, duration, 1e-9);
  EXPECT_NEAR(c.stamp - b.stamp, duration, 1e-9);
  EXPECT_EQ(b.ranges, a.ranges);
}

TEST(LoopSourceTest, EmptySourcesAndFailuresEndTheLoop) {
  int opened = 0;
  Scan s;
  LoopingSource empty(OpenScans({}, &opened));
  EXPECT_EQ(empty.Next(&s).code(), StatusCode::kEndOfData);
  EXPECT_EQ(empty.laps(), 0u);

  LoopingSource unopenable([]() -> StatusOr<ScanSource> { return Status::NotFound("no such log"); });
  EXPECT_EQ(unopenable.Next(&s).code(), StatusCode::kNotFound);

  // A read error is passed on, not taken for the end of the pass.
  LoopingSource failing([]() -> StatusOr<ScanSource> {
    return ScanSource([](Scan*) { return Status::IoError("truncated record"); });
  });
  EXPECT_EQ(failing.Next(&s).code(), StatusCode::kIoError);

  // Stamps that do not advance leave no period to loop with.
  Scan still = testing::SyntheticScan(0);
  still.ranges.resize(1);
  LoopingSource frozen(OpenScans({still, still}, &opened));
  ASSERT_TRUE(frozen.Next(&s).ok());
  ASSERT_TRUE(frozen.Next(&s).ok());
  EXPECT_EQ(frozen.Next(&s).code(), StatusCode::kInvalidInput);
}

// The live soak's source: the soak_eight lap from the simulator, opened
// afresh at each wrap (as `reflo fake-r2000 --scenario=soak_eight --loop`).
TEST(LoopSourceTest, TheSoakLapLoopsSeamlessly) {
  sim::ScenarioParams params;
  auto scenario = sim::MakeScenario("soak_eight", params);
  ASSERT_TRUE(scenario.ok());
  auto shared = std::make_shared<sim::Scenario>(std::move(*scenario));
  LoopingSource loop([shared]() -> StatusOr<ScanSource> {
    auto simulator = std::make_shared<sim::ScanSimulator>(*shared, 1);
    return ScanSource([simulator](Scan* s) {
      PoseRecord truth;
      return simulator->Next(s, &truth) ? Status::Ok() : Status::EndOfData();
    });
  });
  std::vector<Scan> lap;
  Scan s;
  while (loop.laps() == 0) {
    ASSERT_TRUE(loop.Next(&s).ok());
    if (loop.laps() == 0) lap.push_back(s);
  }
  // 153.4 s at 20 Hz: 3068 scans, the lap's end one period before its start.
  // The stamps are epoch seconds (1.7e9 s: a double resolves 2.4e-7 s), so 1 us.
  ASSERT_EQ(lap.size(), 3068u);
  const double period = 0.05, tolerance_s = 1e-6;
  EXPECT_NEAR(s.stamp - lap.back().stamp, period, tolerance_s);
  EXPECT_NEAR(s.stamp - lap.front().stamp, 153.4, tolerance_s);
  EXPECT_EQ(s.ranges, lap.front().ranges);  // the same seed: the same scans
  for (size_t i = 1; i < 20; ++i) {
    ASSERT_TRUE(loop.Next(&s).ok());
    EXPECT_EQ(s.ranges, lap[i].ranges) << i;
    EXPECT_NEAR(s.stamp - lap[i].stamp, 153.4, tolerance_s) << i;
  }
}

}  // namespace
}  // namespace reflo::live
