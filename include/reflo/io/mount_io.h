// Mounting calibration YAML (interfaces.md section 5).
#ifndef REFLO_IO_MOUNT_IO_H_
#define REFLO_IO_MOUNT_IO_H_

#include <string>
#include <vector>

#include "reflo/common/status.h"
#include "reflo/core/types.h"

namespace reflo {

StatusOr<Mount> ReadMount(const std::string& path);
// Atomic; writes sigma when mount.has_sigma. `comments` lines are written as
// "# ..." after the version line (e.g. "y held at its prior: unobservable").
Status WriteMount(const std::string& path, const Mount& mount,
                  const std::vector<std::string>& comments = {});

}  // namespace reflo

#endif  // REFLO_IO_MOUNT_IO_H_
