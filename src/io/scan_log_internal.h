// Factories behind ScanReader::Open, one per format.
#ifndef REFLO_SRC_IO_SCAN_LOG_INTERNAL_H_
#define REFLO_SRC_IO_SCAN_LOG_INTERNAL_H_

#include <memory>

#include "reflo/io/scan_log.h"
#include "text_util.h"

namespace reflo::io_internal {

// `lines` has not been read yet.
StatusOr<std::unique_ptr<ScanReader>> OpenNativeScanReader(std::unique_ptr<LineReader> lines);
StatusOr<std::unique_ptr<ScanReader>> OpenSorlaScanReader(std::unique_ptr<LineReader> lines,
                                                          const ScanReaderOptions& options);

inline constexpr char kNativeScanHeader[] = "# reflo-scans 1";
inline constexpr char kNativeScanMagic[] = "# reflo-scans";

}  // namespace reflo::io_internal

#endif  // REFLO_SRC_IO_SCAN_LOG_INTERNAL_H_
