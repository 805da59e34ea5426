// Pose CSV (interfaces.md section 6): stamp,x,y,theta,status,rms,matched[,extra...]
#ifndef REFLO_IO_POSE_CSV_H_
#define REFLO_IO_POSE_CSV_H_

#include <memory>
#include <string>
#include <vector>

#include "reflo/common/status.h"
#include "reflo/core/types.h"

namespace reflo {

class PoseCsvWriter {
 public:
  // extra_columns are appended after `matched`; every record must carry them
  // in PoseRecord::extra in the same order. Atomic: the file appears on Close().
  static StatusOr<std::unique_ptr<PoseCsvWriter>> Open(const std::string& path,
                                                       const std::vector<std::string>& extra_columns = {});
  virtual ~PoseCsvWriter() = default;
  virtual Status Write(const PoseRecord& record) = 0;
  virtual Status Flush() = 0;  // makes rows written so far durable in the temp file
  virtual Status Close() = 0;
};

// Reads a whole pose CSV; extra columns land in PoseRecord::extra.
StatusOr<std::vector<PoseRecord>> ReadPoseCsv(const std::string& path);

}  // namespace reflo

#endif  // REFLO_IO_POSE_CSV_H_
