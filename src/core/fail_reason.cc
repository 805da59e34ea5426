#include "reflo/core/fail_reason.h"

namespace reflo {

const char* ToString(FailReason reason) {
  switch (reason) {
    case FailReason::kNone:
      return "";
    case FailReason::kNoDetections:
      return "no_detections";
    case FailReason::kFewDetections:
      return "few_detections";
    case FailReason::kNoAssociation:
      return "no_association";
    case FailReason::kWeakGeometry:
      return "weak_geometry";
    case FailReason::kRms:
      return "rms";
    case FailReason::kJump:
      return "jump";
    case FailReason::kInitNoHypothesis:
      return "init_no_hypothesis";
    case FailReason::kInitAmbiguous:
      return "init_ambiguous";
    case FailReason::kTentative:
      return "tentative";
    case FailReason::kRelocAmbiguous:
      return "reloc_ambiguous";
    case FailReason::kInvalidScan:
      return "invalid_scan";
  }
  return "?";
}

std::optional<FailReason> ParseFailReason(std::string_view word) {
  for (FailReason r : kAllFailReasons) {
    if (word == ToString(r)) return r;
  }
  return std::nullopt;
}

}  // namespace reflo
