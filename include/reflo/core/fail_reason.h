// Why a scan was not localized (status 0, 4 or 5): the `reason` column of the
// pose CSV (interfaces.md section 9), the reason code of the CAN quality frame
// and the per-reason counts of the `localize` / `run` summaries. The codes are
// part of the CAN contract (calib/reflo.dbc): never renumber, only append.
#ifndef REFLO_CORE_FAIL_REASON_H_
#define REFLO_CORE_FAIL_REASON_H_

#include <cstdint>
#include <optional>
#include <string_view>

namespace reflo {

enum class FailReason : uint8_t {
  kNone = 0,              // localized (status 1-3): the CSV column is empty
  kNoDetections = 1,      // the scan held no reflector detection
  kFewDetections = 2,     // fewer detections than a fix needs
  kNoAssociation = 3,     // detections, but too few matched the map (gated and relocalization)
  kWeakGeometry = 4,      // matched, but the pose's position 1-sigma exceeds the gate
  kRms = 5,               // matched, but the residual RMS exceeds status.normal_rms
  kJump = 6,              // the fix lies beyond what the vehicle can move since the last one
  kInitNoHypothesis = 7,  // (re-)initialization found no pose that explains the detections
  kInitAmbiguous = 8,     // (re-)initialization found two poses that explain them equally well
  kTentative = 9,         // a fix made before the velocity was known: seeds the track, not reported
  kRelocAmbiguous = 10,   // the in-track relocalization found two poses near the prediction
  kInvalidScan = 11,      // the scan has no beams or no usable clock
};

inline constexpr FailReason kAllFailReasons[] = {
    FailReason::kNone,          FailReason::kNoDetections,     FailReason::kFewDetections,
    FailReason::kNoAssociation, FailReason::kWeakGeometry,     FailReason::kRms,
    FailReason::kJump,          FailReason::kInitNoHypothesis, FailReason::kInitAmbiguous,
    FailReason::kTentative,     FailReason::kRelocAmbiguous,   FailReason::kInvalidScan,
};
inline constexpr int kNumFailReasons = static_cast<int>(sizeof(kAllFailReasons) / sizeof(kAllFailReasons[0]));

// The CSV word: "" for kNone, else e.g. "no_association". Header-only, so
// that the file formats (reflo_io) need core's headers, not its library.
inline const char* ToString(FailReason reason) {
  switch (reason) {
    case FailReason::kNone: return "";
    case FailReason::kNoDetections: return "no_detections";
    case FailReason::kFewDetections: return "few_detections";
    case FailReason::kNoAssociation: return "no_association";
    case FailReason::kWeakGeometry: return "weak_geometry";
    case FailReason::kRms: return "rms";
    case FailReason::kJump: return "jump";
    case FailReason::kInitNoHypothesis: return "init_no_hypothesis";
    case FailReason::kInitAmbiguous: return "init_ambiguous";
    case FailReason::kTentative: return "tentative";
    case FailReason::kRelocAmbiguous: return "reloc_ambiguous";
    case FailReason::kInvalidScan: return "invalid_scan";
  }
  return "?";
}

// The inverse of ToString ("" gives kNone); nullopt for an unknown word.
inline std::optional<FailReason> ParseFailReason(std::string_view word) {
  for (FailReason r : kAllFailReasons) {
    if (word == ToString(r)) return r;
  }
  return std::nullopt;
}

inline uint8_t FailReasonCode(FailReason reason) { return static_cast<uint8_t>(reason); }

}  // namespace reflo

#endif  // REFLO_CORE_FAIL_REASON_H_
