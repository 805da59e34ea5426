// Strict YAML helpers for the map and mount readers: every value is checked
// with the same number parser as the text formats, and every error names the
// line (yaml-cpp marks are 0-based).
#ifndef REFLO_SRC_IO_YAML_UTIL_H_
#define REFLO_SRC_IO_YAML_UTIL_H_

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <string>

#include "reflo/common/status.h"

namespace reflo::io_internal {

long LineOf(const YAML::Node& node);
// Line 1 must be exactly `header` ("# reflo-map 1").
Status CheckVersionLine(const std::string& path, const std::string& header);
// Parses the file; syntax errors become "FILE:LINE: ...".
StatusOr<YAML::Node> LoadYaml(const std::string& path);
// `node` must be a mapping whose keys are all in `allowed`.
Status CheckKeys(const std::string& path, const YAML::Node& node, const char* what,
                 std::initializer_list<const char*> allowed);
// A finite number under `key` of the mapping `parent`.
Status ReadNumber(const std::string& path, const YAML::Node& parent, const char* key, double* value);
Status ReadInt(const std::string& path, const YAML::Node& parent, const char* key, int* value);
Status ReadBool(const std::string& path, const YAML::Node& parent, const char* key, bool* value);

}  // namespace reflo::io_internal

#endif  // REFLO_SRC_IO_YAML_UTIL_H_
