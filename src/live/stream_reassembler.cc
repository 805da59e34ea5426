#include "reflo/live/stream_reassembler.h"

#include <cstring>

namespace reflo::live {

void StreamReassembler::Feed(const uint8_t* data, size_t size) {
  if (start_ > 0 && start_ >= buffer_.size() / 2) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(start_));
    start_ = 0;
  }
  buffer_.insert(buffer_.end(), data, data + size);
}

void StreamReassembler::Reset() {
  buffer_.clear();
  start_ = 0;
  in_garbage_ = false;
}

void StreamReassembler::Skip(size_t n) {
  start_ += n;
  counters_.skipped_bytes += n;
  if (!in_garbage_) {
    ++counters_.resyncs;
    in_garbage_ = true;
  }
}

bool StreamReassembler::Next(Packet* packet) {
  for (;;) {
    const uint8_t* d = buffer_.data() + start_;
    const size_t n = buffer_.size() - start_;
    // Find "5C A2 4x 00" (x = 1..3).
    size_t i = 0;
    while (i + 4 <= n && !(d[i] == 0x5C && d[i + 1] == 0xA2 && d[i + 2] >= 0x41 && d[i + 2] <= 0x43 &&
                           d[i + 3] == 0x00)) {
      ++i;
    }
    if (i + 4 > n) {
      // Keep the last 3 bytes: they may be the start of a magic.
      const size_t keep = n < 3 ? n : 3;
      if (n - keep > 0) Skip(n - keep);
      return false;
    }
    if (i > 0) Skip(i);
    d = buffer_.data() + start_;
    const size_t avail = buffer_.size() - start_;
    if (avail < 10) return false;
    const uint32_t packet_size = uint32_t{d[4]} | (uint32_t{d[5]} << 8) | (uint32_t{d[6]} << 16) |
                                 (uint32_t{d[7]} << 24);
    const uint16_t header_size = static_cast<uint16_t>(d[8] | (d[9] << 8));
    if (packet_size > kMaxPacketSize || header_size < kMinHeaderSize || header_size > packet_size) {
      Skip(1);
      continue;
    }
    // An implausible point count is visible as soon as the header is in; do
    // not wait for (up to 64 KiB of) bytes that a garbage packet_size asks for.
    if (avail >= static_cast<size_t>(kMinHeaderSize)) {
      const uint16_t points = static_cast<uint16_t>(d[40] | (d[41] << 8));
      const int bpp = BytesPerPoint(static_cast<PacketType>(d[2]));
      if (static_cast<size_t>(points) * bpp > packet_size - header_size) {
        ++counters_.malformed;
        Skip(1);
        continue;
      }
    }
    if (avail < packet_size) return false;
    const ParseError e = ParsePacket(d, packet_size, packet);
    if (e != ParseError::kOk) {
      ++counters_.malformed;
      Skip(1);
      continue;
    }
    start_ += packet_size;
    in_garbage_ = false;
    ++counters_.packets;
    return true;
  }
}

}  // namespace reflo::live
