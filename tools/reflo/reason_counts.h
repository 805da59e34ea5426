// The per-reason counts of the `localize` and `run` summary lines:
// "reasons: no_association=3 weak_geometry=12", only the non-zero ones, in
// code order; "reasons: none" when no scan had a reason.
#ifndef REFLO_TOOLS_REFLO_REASON_COUNTS_H_
#define REFLO_TOOLS_REFLO_REASON_COUNTS_H_

#include <array>
#include <cstdint>
#include <string>

#include "reflo/core/fail_reason.h"

namespace reflo::cli {

// Indexed by FailReasonCode; [0] (kNone) is not printed.
using ReasonCounts = std::array<uint64_t, kNumFailReasons>;

std::string ReasonCountsText(const ReasonCounts& counts);

}  // namespace reflo::cli

#endif  // REFLO_TOOLS_REFLO_REASON_COUNTS_H_
