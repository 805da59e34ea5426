// Packets -> scans (r2000-protocol.md section 6). A scan is kept when packets
// are missing (their beams are "no return") and flagged partial; two scans are
// never spliced; packets that arrive out of order are rejected and counted.
// Beam times come from the packet time stamps and the scan frequency.
#ifndef REFLO_LIVE_SCAN_ASSEMBLER_H_
#define REFLO_LIVE_SCAN_ASSEMBLER_H_

#include <cstdint>
#include <deque>
#include <functional>

#include "reflo/core/types.h"
#include "reflo/live/packet.h"

namespace reflo::live {

// The most points per scan any R2000 sends (UHD, 25,200 at 10 Hz). A header
// claiming more is corrupt: accepting it would allocate and hand on a scan of
// up to 65,535 "no return" beams.
constexpr int kMaxPointsPerScan = 25200;

// One revolution as delivered by the scanner.
struct AssembledScan {
  Scan scan;                     // stamp on the scanner clock (sync when non-zero, else raw)
  uint16_t scan_number = 0;
  bool partial = false;          // some points never arrived
  int num_points_scan = 0;
  int points_received = 0;
  int packets = 0;               // packets used
  int missing_packets = 0;       // packet_number gaps inside this scan (the tail is not counted)
  uint32_t status_flags = 0;     // OR over the packets
  double scan_frequency_hz = 0;  // from the packet header
  double host_rx_mono = 0;       // s, host steady clock: reception of the scan's last packet
  double host_rx_wall = 0;       // s, host wall clock (epoch): same instant
  double host_minus_scanner = 0; // s, running estimate of host wall clock - scanner clock
};

struct AssemblerCounters {
  uint64_t complete_scans = 0;
  uint64_t partial_scans = 0;
  uint64_t missing_packets = 0;    // gaps in packet_number
  uint64_t out_of_order = 0;       // packets rejected: number or index went backwards / duplicate
  uint64_t inconsistent = 0;       // packets rejected: geometry disagrees with the scan's, or > kMaxPointsPerScan
  uint64_t skipped_scans = 0;      // scan_number jumps (whole scans never seen)
};

class ScanAssembler {
 public:
  using Sink = std::function<void(AssembledScan&&)>;
  explicit ScanAssembler(Sink sink) : sink_(std::move(sink)) {}

  // host_mono / host_wall: reception time of the packet (s).
  void Add(const Packet& packet, double host_mono, double host_wall);
  // Delivers the scan in progress, if any, as partial (silence, reconnect).
  void Flush();
  // Forgets the scan in progress and the scan-number history (after reconnect).
  void Reset();
  const AssemblerCounters& counters() const { return counters_; }

 private:
  void Start(const Packet& packet);
  void Emit();
  void UpdateClockOffset(double sample);

  Sink sink_;
  AssembledScan current_;
  bool active_ = false;
  int next_index_ = 0;             // first index the next packet may have
  int last_packet_number_ = 0;
  int32_t increment_ = 0;
  bool have_last_scan_number_ = false;
  uint16_t last_scan_number_ = 0;
  // Windowed minimum of (host wall - scanner time) per packet.
  std::deque<double> offset_window_;
  double scan_offset_min_ = 1e300;
  double last_emitted_stamp_ = -1e300;  // s, scanner clock: stamps that go back restart the window
  AssemblerCounters counters_;
};

}  // namespace reflo::live

#endif  // REFLO_LIVE_SCAN_ASSEMBLER_H_
