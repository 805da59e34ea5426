#include "reflo/can/quantize.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>

#include "reflo/core/pose2.h"

namespace reflo::can {
namespace {

TEST(QuantizeTest, RoundsHalfAwayFromZero) {
  // Decimal halves of a millimetre: 2.5 mm -> 3, -2.5 mm -> -3, 0.5 -> 1.
  EXPECT_EQ(Quantize(0.0025, 1e3, INT32_MIN, INT32_MAX).value, 3);
  EXPECT_EQ(Quantize(-0.0025, 1e3, INT32_MIN, INT32_MAX).value, -3);
  EXPECT_EQ(Quantize(0.0005, 1e3, INT32_MIN, INT32_MAX).value, 1);
  EXPECT_EQ(Quantize(-0.0005, 1e3, INT32_MIN, INT32_MAX).value, -1);
  EXPECT_EQ(Quantize(0.00049, 1e3, INT32_MIN, INT32_MAX).value, 0);
  EXPECT_EQ(Quantize(5.2754, 1e3, INT32_MIN, INT32_MAX).value, 5275);
  EXPECT_EQ(Quantize(-0.1175, 1e3, INT32_MIN, INT32_MAX).value, -118);
  EXPECT_EQ(Quantize(0.0025, 1e3, INT32_MIN, INT32_MAX).outcome, QuantizeOutcome::kInRange);
}

TEST(QuantizeTest, ClampsToInt32) {
  const Quantized big = Quantize(3.0e6, 1e3, INT32_MIN, INT32_MAX);  // 3000 km
  EXPECT_EQ(big.value, INT32_MAX);
  EXPECT_EQ(big.outcome, QuantizeOutcome::kClamped);
  const Quantized small = Quantize(-3.0e6, 1e3, INT32_MIN, INT32_MAX);
  EXPECT_EQ(small.value, INT32_MIN);
  EXPECT_EQ(small.outcome, QuantizeOutcome::kClamped);
  // Exactly the largest value that fits is not clamped.
  EXPECT_EQ(Quantize(2147483.647, 1e3, INT32_MIN, INT32_MAX).outcome, QuantizeOutcome::kInRange);
  EXPECT_EQ(Quantize(2147483.648, 1e3, INT32_MIN, INT32_MAX).outcome, QuantizeOutcome::kClamped);
}

TEST(QuantizeTest, NotFinite) {
  const Quantized nan = Quantize(std::nan(""), 1e3, INT32_MIN, INT32_MAX);
  EXPECT_EQ(nan.value, 0);
  EXPECT_EQ(nan.outcome, QuantizeOutcome::kNotFinite);
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(Quantize(inf, 1e3, INT32_MIN, INT32_MAX).value, INT32_MAX);
  EXPECT_EQ(Quantize(-inf, 1e3, INT32_MIN, INT32_MAX).value, INT32_MIN);
  EXPECT_EQ(Quantize(-inf, 1e3, 0, 100).outcome, QuantizeOutcome::kNotFinite);
  // NaN into a range that excludes 0 gives the nearest end.
  EXPECT_EQ(Quantize(std::nan(""), 1.0, 5, 10).value, 5);
}

TEST(HeadingTest, CentiDegreesCounterClockwise) {
  EXPECT_EQ(HeadingToCentiDegrees(0.0).value, 0);
  EXPECT_EQ(HeadingToCentiDegrees(DegToRad(-3.02)).value, -302);
  EXPECT_EQ(HeadingToCentiDegrees(DegToRad(85.31)).value, 8531);
  EXPECT_EQ(HeadingToCentiDegrees(DegToRad(-162.21)).value, -16221);
  EXPECT_EQ(HeadingToCentiDegrees(kPi / 2).value, 9000);
}

TEST(HeadingTest, WrapsIntoHalfOpenRange) {
  EXPECT_EQ(HeadingToCentiDegrees(kPi).value, 18000);
  EXPECT_EQ(HeadingToCentiDegrees(-kPi).value, 18000);  // -180 deg is sent as +180
  // -179.996 deg rounds to -18000.0 and must come out as +18000.
  EXPECT_EQ(HeadingToCentiDegrees(DegToRad(-179.996)).value, 18000);
  EXPECT_EQ(HeadingToCentiDegrees(DegToRad(-179.994)).value, -17999);
  EXPECT_EQ(HeadingToCentiDegrees(DegToRad(179.996)).value, 18000);
  // Angles outside (-pi, pi] are wrapped (the caller need not normalise).
  EXPECT_EQ(HeadingToCentiDegrees(DegToRad(370.0)).value, 1000);
  EXPECT_EQ(HeadingToCentiDegrees(DegToRad(-190.0)).value, 17000);
  EXPECT_EQ(HeadingToCentiDegrees(DegToRad(540.0)).value, 18000);
  for (double deg = -720.0; deg <= 720.0; deg += 0.123) {
    const int64_t c = HeadingToCentiDegrees(DegToRad(deg)).value;
    ASSERT_GT(c, -18000) << deg;
    ASSERT_LE(c, 18000) << deg;
  }
}

TEST(HeadingTest, RoundsHalfAwayFromZero) {
  // 0.005 deg -> 0.5 cdeg -> 1; -0.005 deg -> -1 (within double error of the conversion).
  EXPECT_EQ(HeadingToCentiDegrees(DegToRad(0.00500001)).value, 1);
  EXPECT_EQ(HeadingToCentiDegrees(DegToRad(-0.00500001)).value, -1);
  EXPECT_EQ(HeadingToCentiDegrees(DegToRad(0.00499999)).value, 0);
}

TEST(HeadingTest, NotFinite) {
  const Quantized q = HeadingToCentiDegrees(std::nan(""));
  EXPECT_EQ(q.value, 0);
  EXPECT_EQ(q.outcome, QuantizeOutcome::kNotFinite);
  EXPECT_EQ(HeadingToCentiDegrees(std::numeric_limits<double>::infinity()).outcome,
            QuantizeOutcome::kNotFinite);
}

}  // namespace
}  // namespace reflo::can

namespace reflo::can {
namespace {

TEST(SplitMicrosecondsTest, AgreesWithPrintfSixDecimals) {
  // The pose CSV prints stamps with %.6f; the candump log must show the same digits.
  for (double stamp : {1700000000.0499655, 1700000000.049965, 1700000000.9999996, 0.05, 12.3456785, 0.0}) {
    const SplitStamp t = SplitMicroseconds(stamp, int64_t{9999999999});
    char mine[64], theirs[64];
    std::snprintf(mine, sizeof(mine), "%lld.%06d", static_cast<long long>(t.seconds), t.microseconds);
    std::snprintf(theirs, sizeof(theirs), "%.6f", stamp);
    EXPECT_STREQ(mine, theirs);
  }
  for (int k = 0; k < 2000; ++k) {
    const double stamp = 1700000000.0 + k * 0.0499655 + 0.0000003;
    const SplitStamp t = SplitMicroseconds(stamp, int64_t{9999999999});
    char mine[64], theirs[64];
    std::snprintf(mine, sizeof(mine), "%lld.%06d", static_cast<long long>(t.seconds), t.microseconds);
    std::snprintf(theirs, sizeof(theirs), "%.6f", stamp);
    ASSERT_STREQ(mine, theirs) << k;
  }
}

TEST(SplitMicrosecondsTest, EdgeCases) {
  EXPECT_EQ(SplitMicroseconds(-1.0, 100).outcome, QuantizeOutcome::kClamped);
  EXPECT_EQ(SplitMicroseconds(-1.0, 100).seconds, 0);
  EXPECT_EQ(SplitMicroseconds(std::nan(""), 100).outcome, QuantizeOutcome::kNotFinite);
  const SplitStamp big = SplitMicroseconds(1e12, 100);
  EXPECT_EQ(big.seconds, 100);
  EXPECT_EQ(big.microseconds, 999999);
  EXPECT_EQ(big.outcome, QuantizeOutcome::kClamped);
  const SplitStamp carry = SplitMicroseconds(99.9999999, 100);
  EXPECT_EQ(carry.seconds, 100);
  EXPECT_EQ(carry.microseconds, 0);
  EXPECT_EQ(carry.outcome, QuantizeOutcome::kInRange);
}

}  // namespace
}  // namespace reflo::can
