// Per-format map readers and writers behind ReadMap/WriteMap.
#ifndef REFLO_SRC_IO_MAP_INTERNAL_H_
#define REFLO_SRC_IO_MAP_INTERNAL_H_

#include <string>
#include <unordered_map>

#include "reflo/common/status.h"
#include "reflo/core/types.h"

namespace reflo::io_internal {

StatusOr<ReflectorMap> ReadYamlMap(const std::string& path, int min_reflectors);
StatusOr<ReflectorMap> ReadSorlaMap(const std::string& path, int min_reflectors);
StatusOr<ReflectorMap> ReadImkMap(const std::string& path, int min_reflectors);
std::string FormatYamlMap(const ReflectorMap& map);
std::string FormatSorlaMap(const ReflectorMap& map);

// Checks one reflector as it is read (positive id, finite coordinates, not a
// duplicate); `first_line` remembers where each id was seen.
Status CheckReflector(const std::string& path, long line, const Reflector& r,
                      std::unordered_map<int, long>* first_line);
// The whole-map rules: at least min_reflectors reflectors.
Status CheckMap(const std::string& path, const ReflectorMap& map, int min_reflectors = 3);

inline constexpr char kMapHeader[] = "# reflo-map 1";
inline constexpr int kMinReflectors = 3;

}  // namespace reflo::io_internal

#endif  // REFLO_SRC_IO_MAP_INTERNAL_H_
