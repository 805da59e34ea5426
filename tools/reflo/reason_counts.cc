#include "reason_counts.h"

namespace reflo::cli {

std::string ReasonCountsText(const ReasonCounts& counts) {
  std::string text = "reasons:";
  bool any = false;
  for (FailReason reason : kAllFailReasons) {
    const uint64_t n = counts[FailReasonCode(reason)];
    if (reason == FailReason::kNone || n == 0) continue;
    text += ' ';
    text += ToString(reason);
    text += '=';
    text += std::to_string(n);
    any = true;
  }
  if (!any) text += " none";
  return text;
}

}  // namespace reflo::cli
