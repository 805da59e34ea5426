// Number formatting shared by the writers (maps, mounts, pose CSV) and the
// config dump: the shortest text that reads back to exactly the same double,
// so files are both exact and readable (0.1, not 0.10000000000000001).
#ifndef REFLO_COMMON_FORMAT_H_
#define REFLO_COMMON_FORMAT_H_

#include <cstdio>
#include <cstdlib>
#include <string>

namespace reflo {

inline std::string FormatShortest(double value) {
  char buffer[40];
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buffer, sizeof(buffer), "%.*g", precision, value);
    if (std::strtod(buffer, nullptr) == value) break;
  }
  return buffer;
}

}  // namespace reflo

#endif  // REFLO_COMMON_FORMAT_H_
