// The `candump -l` log format (can-utils), read and written:
//
//   (1700000000.049965) can0 245#FFFFFF8B0000149B
//
// time stamp in seconds with exactly six decimals (ten-digit zero-padded
// seconds, as candump prints them), interface name, ID in hex (3 digits for
// 11-bit IDs, 8 for 29-bit ones), '#', data bytes in upper-case hex.
// can-utils (log2asc, canplayer) and python-can (CanutilsLogReader) read it.
#ifndef REFLO_CAN_CANDUMP_H_
#define REFLO_CAN_CANDUMP_H_

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

#include "reflo/can/can_frame.h"
#include "reflo/can/can_sink.h"
#include "reflo/common/status.h"

namespace reflo {
class AtomicFileWriter;
}

namespace reflo::can {

// Long enough for any classic-CAN candump line plus the newline and NUL.
constexpr size_t kCandumpLineMax = 96;

// Writes one line with a trailing '\n' into buf; returns its length. A stamp
// below zero or not finite is written as 0 (candump has no sign); the
// stamp is rounded to whole microseconds.
size_t FormatCandumpLine(const CanFrame& frame, double stamp, const char* iface, char* buf, size_t size);

enum class CandumpLine : uint8_t {
  kFrame = 0,  // a classic 11-bit data frame: *frame and *stamp set
  kBlank,      // empty or whitespace only
  kOther,      // well-formed but not an 11-bit data frame (29-bit ID, RTR, CAN FD, error frame)
  kBad,        // malformed: *error says why
};

CandumpLine ParseCandumpLine(std::string_view line, CanFrame* frame, double* stamp, std::string* error);

struct CandumpSinkOptions {
  std::string path;                 // the log to write (atomically: temp file, renamed on Close)
  std::string iface_name = "can0";  // interface name written on every line
  int flush_every_frames = 60;      // frames between flushes of the temp file (60 = 1 s at 20 Hz, 3 frames)

  Status Validate() const;
};

class CandumpSink : public CanSink {
 public:
  static StatusOr<std::unique_ptr<CandumpSink>> Open(const CandumpSinkOptions& options);
  ~CandumpSink() override;  // without Close() the temp file is removed

  SendResult Send(const CanFrame& frame, double stamp) override;
  // Flushes and renames the log onto its path; an earlier write error is reported here.
  Status Close() override;
  const std::string& name() const override { return name_; }

 private:
  CandumpSink(const CandumpSinkOptions& options, std::unique_ptr<AtomicFileWriter> file);
  const CandumpSinkOptions options_;
  const std::string name_;
  std::unique_ptr<AtomicFileWriter> file_;
  int since_flush_ = 0;
  bool write_failed_ = false;
  bool closed_ = false;
};

}  // namespace reflo::can

#endif  // REFLO_CAN_CANDUMP_H_
