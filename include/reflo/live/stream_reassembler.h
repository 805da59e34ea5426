// TCP scan-data stream -> packets (r2000-protocol.md section 6). Bytes arrive
// in arbitrary chunks; packets are found by their magic and known type, taken
// whole once packet_size bytes are buffered, and garbage is skipped and counted.
#ifndef REFLO_LIVE_STREAM_REASSEMBLER_H_
#define REFLO_LIVE_STREAM_REASSEMBLER_H_

#include <cstddef>
#include <cstdint>
#include <vector>

#include "reflo/live/packet.h"

namespace reflo::live {

struct StreamCounters {
  uint64_t packets = 0;         // packets returned
  uint64_t resyncs = 0;         // runs of skipped bytes (bad magic, garbage, implausible header)
  uint64_t skipped_bytes = 0;   // bytes thrown away while resynchronising
  uint64_t malformed = 0;       // candidate packets that failed ParsePacket (other than truncation)
};

class StreamReassembler {
 public:
  void Feed(const uint8_t* data, size_t size);
  // Returns true and fills *packet when a whole packet is available.
  bool Next(Packet* packet);
  // Drops everything buffered (after a reconnect the old bytes mean nothing).
  void Reset();
  size_t buffered() const { return buffer_.size() - start_; }
  const StreamCounters& counters() const { return counters_; }

 private:
  void Skip(size_t n);
  std::vector<uint8_t> buffer_;
  size_t start_ = 0;
  bool in_garbage_ = false;
  StreamCounters counters_;
};

}  // namespace reflo::live

#endif  // REFLO_LIVE_STREAM_REASSEMBLER_H_
