// The last good pose of `reflo run`, saved atomically (temporary file, fsync,
// rename) so that a restart can warm-start the localizer:
//
//   # reflo-state 1
//   stamp x y theta status
//   5663.554000 1.234567 -0.456789 0.0123456 1
#ifndef REFLO_LIVE_STATE_FILE_H_
#define REFLO_LIVE_STATE_FILE_H_

#include <string>

#include "reflo/common/status.h"
#include "reflo/core/pose2.h"
#include "reflo/core/types.h"

namespace reflo::live {

struct SavedState {
  double stamp = 0.0;  // s, scanner clock of the run that wrote it
  Pose2 T_map_vehicle;
  NavStatus status = NavStatus::kNotLocalized;
};

Status SaveState(const std::string& path, const SavedState& state);
// kNotFound when there is no file; kInvalidInput (naming file:line) when it is malformed.
StatusOr<SavedState> LoadState(const std::string& path);

}  // namespace reflo::live

#endif  // REFLO_LIVE_STATE_FILE_H_
