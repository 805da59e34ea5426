// The CAN side of `reflo localize` and `reflo run`: each LocalizationResult
// becomes one cycle of frames (cycle_encoder.h) handed to every configured
// sink (candump log, SocketCAN). Publish() neither blocks nor allocates in
// steady state; frames a sink cannot take are dropped and counted.
#ifndef REFLO_CAN_CAN_OUTPUT_H_
#define REFLO_CAN_CAN_OUTPUT_H_

#include <memory>
#include <string>
#include <vector>

#include "reflo/can/can_sink.h"
#include "reflo/can/cycle_encoder.h"
#include "reflo/can/extension_frames.h"
#include "reflo/can/input_frames.h"
#include "reflo/common/status.h"
#include "reflo/core/localizer.h"

namespace reflo::can {

class SocketCanSink;

struct CanOutputOptions {
  SorlaFrameOptions sorla;              // the three SORLA frames (device ID, settings, status 4/5 policy)
  ExtensionFrameOptions extensions;     // quality / velocity / covariance / timestamp, all off by default
  InputFrameOptions input;              // frames read from the bus (live program), off by default
  std::string candump_path;             // candump -l log to write; empty = none
  std::string candump_iface = "can0";   // interface name written in the candump log
  int candump_flush_every_frames = 60;  // frames between flushes of the log's temp file
  std::string socketcan_iface;          // SocketCAN interface to send on; empty = none
  double socketcan_initial_backoff_s = 0.1;  // s, first wait after the interface went down
  double socketcan_max_backoff_s = 5.0;      // s, longest wait between retries

  // Also checks that no extension/input ID collides with another.
  Status Validate() const;
};

struct CanOutputCounters {
  uint64_t cycles = 0;      // Publish() calls
  uint64_t frames = 0;      // frames encoded (each goes to every sink)
  EncoderCounters encoder;  // clamped values, non-finite poses
  SinkCounters sinks;       // summed over all sinks
};

class CanOutput {
 public:
  // Opens the sinks the options name. kNotFound/kUnavailable for a missing
  // SocketCAN interface, kInvalidInput for bad options, kIoError when the log
  // cannot be created.
  static StatusOr<std::unique_ptr<CanOutput>> Create(const CanOutputOptions& options);
  // With caller-made sinks (tests; extra sinks of the live program).
  static StatusOr<std::unique_ptr<CanOutput>> CreateWithSinks(const CanOutputOptions& options,
                                                              std::vector<std::unique_ptr<CanSink>> sinks);
  ~CanOutput();
  CanOutput(const CanOutput&) = delete;
  CanOutput& operator=(const CanOutput&) = delete;

  // Sends one scan's frames, stamped with result.stamp, to every sink.
  void Publish(const LocalizationResult& result);

  // Frames read per PollInput call at most, so that a flooded bus cannot stall the scan loop.
  static constexpr int kMaxInputFramesPerPoll = 64;

  // Non-blocking: decodes every input frame waiting on the SocketCAN sink
  // (when input frames are enabled) into out (cleared first; reserve it to
  // stay allocation-free). Returns the number of commands.
  int PollInput(double stamp, std::vector<InputCommand>* out);
  bool input_enabled() const { return options_.input.enabled; }
  const InputCounters& input_counters() const { return input_.counters(); }

  // Closes every sink (the candump log appears now); the first error is returned.
  Status Close();

  CanOutputCounters counters() const;
  const std::vector<std::unique_ptr<CanSink>>& sinks() const { return sinks_; }
  // One line for logs: "can: 1200 cycles, 3600 frames; socketcan:can0 sent 3590 dropped 10 (queue 10 ...)".
  std::string Summary() const;

 private:
  CanOutput(const CanOutputOptions& options, std::vector<std::unique_ptr<CanSink>> sinks);
  const CanOutputOptions options_;
  CycleEncoder encoder_;
  InputFrameDecoder input_;
  std::vector<std::unique_ptr<CanSink>> sinks_;
  SocketCanSink* socketcan_ = nullptr;  // owned by sinks_, for input
  CycleFrames frames_;
  uint64_t cycles_ = 0;
  uint64_t frames_sent_ = 0;
  bool closed_ = false;
};

}  // namespace reflo::can

#endif  // REFLO_CAN_CAN_OUTPUT_H_
