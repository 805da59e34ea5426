#include "reflo/live/status_flags.h"

namespace reflo::live {
namespace {

struct FlagBit {
  int bit;
  const char* name;
  FlagAction action;
};

// r2000-protocol.md section 5. Bits 0, 8, 16, 30 are [unverified] there.
constexpr FlagBit kBits[] = {
    {0, "scan_data_info", FlagAction::kUse},
    {1, "new_settings", FlagAction::kDrop},
    {2, "invalid_data", FlagAction::kDrop},
    {3, "unstable_rotation", FlagAction::kDrop},
    {4, "skipped_packets", FlagAction::kLog},
    {8, "device_warning", FlagAction::kLog},
    {10, "low_temperature_warning", FlagAction::kLog},
    {11, "high_temperature_warning", FlagAction::kLog},
    {12, "cpu_overload_warning", FlagAction::kLog},
    {16, "device_error", FlagAction::kDegrade},
    {18, "low_temperature_error", FlagAction::kDegrade},
    {19, "high_temperature_error", FlagAction::kDegrade},
    {20, "cpu_overload_error", FlagAction::kDegrade},
    {30, "device_defect", FlagAction::kDefect},
};

}  // namespace

FlagDiagnosis DiagnoseStatusFlags(uint32_t flags) {
  FlagDiagnosis d;
  for (const FlagBit& b : kBits) {
    if ((flags & (1u << b.bit)) == 0) continue;
    if (b.action > d.action) d.action = b.action;
    if (!d.text.empty()) d.text += ",";
    d.text += b.name;
  }
  uint32_t known = 0;
  for (const FlagBit& b : kBits) known |= 1u << b.bit;
  if (flags & ~known) {
    if (!d.text.empty()) d.text += ",";
    d.text += "unknown_bits";
    if (d.action < FlagAction::kLog) d.action = FlagAction::kLog;
  }
  d.new_settings = (flags & kFlagNewSettings) != 0;
  d.skipped_packets = (flags & kFlagSkippedPackets) != 0;
  return d;
}

}  // namespace reflo::live
