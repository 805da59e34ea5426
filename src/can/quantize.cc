#include "reflo/can/quantize.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "reflo/core/pose2.h"

namespace reflo::can {

Quantized Quantize(double value, double units_per_si, int64_t lo, int64_t hi) {
  Quantized q;
  if (std::isnan(value)) {
    q.outcome = QuantizeOutcome::kNotFinite;
    q.value = 0 < lo ? lo : (0 > hi ? hi : 0);
    return q;
  }
  if (std::isinf(value)) {
    q.outcome = QuantizeOutcome::kNotFinite;
    q.value = (value > 0) == (units_per_si > 0) ? hi : lo;
    return q;
  }
  const double scaled = std::round(value * units_per_si);
  // Compare in double: the bounds are well inside double's exact integer range.
  if (scaled > static_cast<double>(hi)) {
    q.value = hi;
    q.outcome = QuantizeOutcome::kClamped;
  } else if (scaled < static_cast<double>(lo)) {
    q.value = lo;
    q.outcome = QuantizeOutcome::kClamped;
  } else {
    q.value = static_cast<int64_t>(scaled);
  }
  return q;
}

Quantized HeadingToCentiDegrees(double theta_rad) {
  Quantized q;
  if (!std::isfinite(theta_rad)) {
    q.outcome = QuantizeOutcome::kNotFinite;
    return q;
  }
  // Wrap first so that the scaled value stays small, round, then wrap the
  // integer once more: rounding can land exactly on -18000.
  int64_t c = static_cast<int64_t>(std::round(RadToDeg(NormalizeAngle(theta_rad)) * 100.0));
  if (c <= -18000) c += 36000;
  if (c > 18000) c -= 36000;
  q.value = c;
  return q;
}

SplitStamp SplitMicroseconds(double stamp, int64_t max_seconds) {
  SplitStamp out;
  if (!std::isfinite(stamp)) {
    out.outcome = QuantizeOutcome::kNotFinite;
    return out;
  }
  if (stamp < 0.0) {
    out.outcome = QuantizeOutcome::kClamped;
    return out;
  }
  if (stamp >= static_cast<double>(max_seconds) + 1.0) {
    out.seconds = max_seconds;
    out.microseconds = 999999;
    out.outcome = QuantizeOutcome::kClamped;
    return out;
  }
  double whole = std::floor(stamp);
  // stamp - whole is exact in double; printf rounds that exact value the way
  // it rounds the whole stamp, so ties agree digit for digit ("0.345678" or "1.000000").
  char digits[32];
  std::snprintf(digits, sizeof(digits), "%.6f", stamp - whole);
  int64_t us = (digits[0] - '0') * 1000000 + std::atoi(digits + 2);
  if (us >= 1000000) {
    whole += 1.0;
    us -= 1000000;
  }
  out.seconds = static_cast<int64_t>(whole);
  out.microseconds = static_cast<int32_t>(us);
  if (out.seconds > max_seconds) {
    out.seconds = max_seconds;
    out.microseconds = 999999;
    out.outcome = QuantizeOutcome::kClamped;
  }
  return out;
}

}  // namespace reflo::can
