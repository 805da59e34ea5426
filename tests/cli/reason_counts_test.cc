// The per-reason counts of the `localize` and `run` summary lines.
#include "reason_counts.h"

#include <gtest/gtest.h>

namespace reflo::cli {
namespace {

TEST(ReasonCountsText, NoneWhenNoScanHadAReason) {
  ReasonCounts counts{};
  EXPECT_EQ(ReasonCountsText(counts), "reasons: none");
  counts[FailReasonCode(FailReason::kNone)] = 1234;  // localized scans are not a reason
  EXPECT_EQ(ReasonCountsText(counts), "reasons: none");
}

TEST(ReasonCountsText, OnlyNonZeroReasonsInCodeOrder) {
  ReasonCounts counts{};
  counts[FailReasonCode(FailReason::kWeakGeometry)] = 12;
  counts[FailReasonCode(FailReason::kNoAssociation)] = 3;
  counts[FailReasonCode(FailReason::kNone)] = 40;
  EXPECT_EQ(ReasonCountsText(counts), "reasons: no_association=3 weak_geometry=12");
}

TEST(ReasonCountsText, EveryReasonAndLargeCounts) {
  ReasonCounts counts{};
  std::string expected = "reasons:";
  for (FailReason r : kAllFailReasons) {
    if (r == FailReason::kNone) continue;
    counts[FailReasonCode(r)] = 18446744073709551615ull - FailReasonCode(r);
    expected += std::string(" ") + ToString(r) + "=" + std::to_string(counts[FailReasonCode(r)]);
  }
  EXPECT_EQ(ReasonCountsText(counts), expected);
  EXPECT_NE(expected.find(" invalid_scan=18446744073709551604"), std::string::npos);
}

}  // namespace
}  // namespace reflo::cli
