// The R2000 status_flags word (r2000-protocol.md section 5) decoded into what
// reflo does with a scan. The bit table lives only in status_flags.cc so that it
// can be flipped in one place if a real device numbers the bits differently.
#ifndef REFLO_LIVE_STATUS_FLAGS_H_
#define REFLO_LIVE_STATUS_FLAGS_H_

#include <cstdint>
#include <string>

namespace reflo::live {

enum class FlagAction {
  kUse = 0,      // nothing that matters
  kLog = 1,      // warning: log and count, keep the scan
  kDegrade = 2,  // device error: keep the scan, the sensor is degraded
  kDrop = 3,     // new settings / invalid data / unstable rotation: drop the scan
  kDefect = 4,   // device defect: stop using the sensor, report status 5
};

struct FlagDiagnosis {
  FlagAction action = FlagAction::kUse;  // the most severe action of all set bits
  bool new_settings = false;             // re-read parameters
  bool skipped_packets = false;          // the scanner could not send everything
  std::string text;                      // names of the set bits, comma-separated
};

FlagDiagnosis DiagnoseStatusFlags(uint32_t flags);

// Bit masks (bit 0 = least significant).
constexpr uint32_t kFlagNewSettings = 1u << 1;
constexpr uint32_t kFlagInvalidData = 1u << 2;
constexpr uint32_t kFlagUnstableRotation = 1u << 3;
constexpr uint32_t kFlagSkippedPackets = 1u << 4;
constexpr uint32_t kFlagDeviceDefect = 1u << 30;

}  // namespace reflo::live

#endif  // REFLO_LIVE_STATUS_FLAGS_H_
