// SI value -> integer field of a CAN frame.
//
// Rule for every field reflo sends: scale to the field's unit, round to the
// nearest integer with halves away from zero (std::round: 0.5 mm -> 1 mm,
// -0.5 mm -> -1 mm), then clamp to the field's range. NaN becomes 0; +-inf
// clamps to the range end. The outcome says which of these happened so that
// the caller can count it.
#ifndef REFLO_CAN_QUANTIZE_H_
#define REFLO_CAN_QUANTIZE_H_

#include <cstdint>

namespace reflo::can {

enum class QuantizeOutcome : uint8_t {
  kInRange = 0,    // rounded, no clamping needed
  kClamped = 1,    // beyond the field's range, clamped to its end
  kNotFinite = 2,  // NaN (sent as 0) or +-inf (clamped)
};

struct Quantized {
  int64_t value = 0;
  QuantizeOutcome outcome = QuantizeOutcome::kInRange;
};

// value * units_per_si (e.g. 1000 for mm), rounded half away from zero,
// clamped to [lo, hi]. Multiplying by the integer scale (rather than dividing
// by the resolution) keeps decimal halves such as 0.0025 m -> 2.5 mm exact.
Quantized Quantize(double value, double units_per_si, int64_t lo, int64_t hi);

// Heading in 0.01 deg, counter-clockwise, normalised to (-18000, 18000]
// after rounding (so -179.996 deg is sent as +18000). NaN -> 0 (kNotFinite).
Quantized HeadingToCentiDegrees(double theta_rad);

// A time stamp as whole seconds and microseconds, rounded exactly as
// printf("%.6f") rounds it, so that the candump log and the timestamp frame
// show the same digits as the pose CSV. Negative -> 0 (kClamped), not
// finite -> 0 (kNotFinite); seconds above max_seconds clamp.
struct SplitStamp {
  int64_t seconds = 0;
  int32_t microseconds = 0;  // 0..999999
  QuantizeOutcome outcome = QuantizeOutcome::kInRange;
};
SplitStamp SplitMicroseconds(double stamp, int64_t max_seconds);

}  // namespace reflo::can

#endif  // REFLO_CAN_QUANTIZE_H_
