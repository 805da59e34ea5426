// Wheel odometry CSV (interfaces.md section 8): stamp,v,omega
#ifndef REFLO_IO_ODOMETRY_CSV_H_
#define REFLO_IO_ODOMETRY_CSV_H_

#include <string>
#include <vector>

#include "reflo/common/status.h"
#include "reflo/core/types.h"

namespace reflo {

StatusOr<std::vector<OdomSample>> ReadOdometry(const std::string& path);
Status WriteOdometry(const std::string& path, const std::vector<OdomSample>& samples);  // atomic

}  // namespace reflo

#endif  // REFLO_IO_ODOMETRY_CSV_H_
