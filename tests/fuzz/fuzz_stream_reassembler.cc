// The TCP scan-data stream: bytes in chunks whose sizes come from the input
// (first byte: chunk size), through StreamReassembler and ScanAssembler, as
// the driver's receive loop runs them. Buffered bytes and scans must stay
// bounded.
#include <cstdlib>

#include "reflo/live/scan_assembler.h"
#include "reflo/live/stream_reassembler.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const size_t chunk = 1 + data[0] * 7;
  ++data;
  --size;
  reflo::live::StreamReassembler reassembler;
  long scans = 0;
  reflo::live::ScanAssembler assembler([&scans](reflo::live::AssembledScan&& scan) {
    if (scan.scan.ranges.size() != scan.scan.intensities.size()) std::abort();
    if (scan.scan.ranges.size() > static_cast<size_t>(reflo::live::kMaxPointsPerScan)) std::abort();
    ++scans;
  });
  reflo::live::Packet packet;
  double t = 0.0;
  for (size_t offset = 0; offset < size; offset += chunk) {
    const size_t n = offset + chunk <= size ? chunk : size - offset;
    reassembler.Feed(data + offset, n);
    while (reassembler.Next(&packet)) {
      assembler.Add(packet, t, 1.7e9 + t);
      t += 0.001;
    }
    if (reassembler.buffered() > 2 * reflo::live::kMaxPacketSize + chunk) std::abort();
  }
  assembler.Flush();
  return 0;
}
