// Reflector maps (interfaces.md section 4): native YAML (.yaml/.yml),
// legacy SORLA (.txt, mm), SICK NAV350 (.imk, read only). Chosen by extension.
#ifndef REFLO_IO_MAP_IO_H_
#define REFLO_IO_MAP_IO_H_

#include <string>

#include "reflo/common/status.h"
#include "reflo/core/types.h"

namespace reflo {

// Errors name the file and line: duplicate IDs, non-numeric fields, NaN,
// fewer than 3 reflectors, unknown extension, empty or missing file.
StatusOr<ReflectorMap> ReadMap(const std::string& path);
// Atomic. .txt writes the five SORLA header lines with the true row count.
Status WriteMap(const std::string& path, const ReflectorMap& map);

}  // namespace reflo

#endif  // REFLO_IO_MAP_IO_H_
