#include "reflo/live/scan_assembler.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "reflo/core/pose2.h"

namespace reflo::live {
namespace {

constexpr size_t kOffsetWindowScans = 200;  // 10 s at 20 Hz
constexpr double kTenThousandthDegToRad = kPi / 180.0 / 10000.0;

double PacketTime(const PacketHeader& h) {
  return NtpToSeconds(h.timestamp_sync != 0 ? h.timestamp_sync : h.timestamp_raw);
}

}  // namespace

void ScanAssembler::Reset() {
  active_ = false;
  have_last_scan_number_ = false;
  offset_window_.clear();
  scan_offset_min_ = 1e300;
  last_emitted_stamp_ = -1e300;
}

void ScanAssembler::Start(const Packet& packet) {
  const PacketHeader& h = packet.header;
  AssembledScan& s = current_;
  s.scan_number = h.scan_number;
  s.partial = false;
  s.num_points_scan = h.num_points_scan;
  s.points_received = 0;
  s.packets = 0;
  s.missing_packets = 0;
  s.status_flags = 0;
  s.scan_frequency_hz = h.scan_frequency_mhz / 1000.0;
  Scan& scan = s.scan;
  scan.ranges.assign(h.num_points_scan, 0.0);
  scan.intensities.assign(h.num_points_scan, 0.0);
  scan.angle_increment = h.angular_increment * kTenThousandthDegToRad;
  // -180 deg stays -pi (as in the native scan log); only values outside
  // [-pi, pi] are wrapped.
  scan.angle_min = (static_cast<double>(h.first_angle) - static_cast<double>(h.first_index) * h.angular_increment) *
                   kTenThousandthDegToRad;
  if (std::abs(scan.angle_min) > kPi) scan.angle_min = NormalizeAngle(scan.angle_min);
  // Point spacing in time: |increment| / (360 deg * f) (section 6).
  scan.time_increment = s.scan_frequency_hz > 0.0
                            ? std::abs(h.angular_increment) / 10000.0 / (360.0 * s.scan_frequency_hz)
                            : 0.0;
  scan.stamp = PacketTime(h) - h.first_index * scan.time_increment;
  increment_ = h.angular_increment;
  next_index_ = 0;
  last_packet_number_ = 0;
  scan_offset_min_ = 1e300;
  active_ = true;
  // Whole scans that never arrived.
  if (have_last_scan_number_) {
    const uint16_t expected = static_cast<uint16_t>(last_scan_number_ + 1);
    const uint16_t gap = static_cast<uint16_t>(h.scan_number - expected);
    if (gap != 0 && gap < 1000) counters_.skipped_scans += gap;
  }
}

void ScanAssembler::Add(const Packet& packet, double host_mono, double host_wall) {
  const PacketHeader& h = packet.header;
  if (h.num_points_scan == 0 || h.num_points_scan > kMaxPointsPerScan || h.num_points_packet == 0 ||
      static_cast<int>(h.first_index) + h.num_points_packet > h.num_points_scan) {
    ++counters_.inconsistent;
    return;
  }
  if (active_ && h.scan_number != current_.scan_number) Emit();
  if (!active_) {
    // A late packet of the scan just delivered must not start a new one.
    if (have_last_scan_number_ && h.scan_number == last_scan_number_) {
      ++counters_.out_of_order;
      return;
    }
    Start(packet);
  }
  AssembledScan& s = current_;
  if (h.num_points_scan != s.num_points_scan || h.angular_increment != increment_) {
    ++counters_.inconsistent;
    return;
  }
  if (h.packet_number <= last_packet_number_ || h.first_index < next_index_) {
    ++counters_.out_of_order;
    return;
  }
  const int gap = h.packet_number - last_packet_number_ - 1;
  if (gap > 0) {
    s.missing_packets += gap;
    counters_.missing_packets += gap;
  }
  last_packet_number_ = h.packet_number;
  next_index_ = h.first_index + h.num_points_packet;
  ++s.packets;
  s.status_flags |= h.status_flags;
  for (int k = 0; k < h.num_points_packet; ++k) {
    const PacketPoint& pt = packet.points[k];
    const int idx = h.first_index + k;
    if (pt.valid) {
      s.scan.ranges[idx] = pt.distance_mm / 1000.0;
      s.scan.intensities[idx] = pt.amplitude;
    }
  }
  s.points_received += h.num_points_packet;
  s.host_rx_mono = host_mono;
  s.host_rx_wall = host_wall;
  // The packet's last point was measured at its time stamp plus (n-1) point
  // spacings; host reception can only be later, so the minimum difference
  // tracks the clock offset plus the smallest transport delay.
  const double last_point_time = PacketTime(h) + (h.num_points_packet - 1) * s.scan.time_increment;
  scan_offset_min_ = std::min(scan_offset_min_, host_wall - last_point_time);
  if (next_index_ == s.num_points_scan) Emit();
}

void ScanAssembler::UpdateClockOffset(double sample) {
  offset_window_.push_back(sample);
  if (offset_window_.size() > kOffsetWindowScans) offset_window_.pop_front();
}

void ScanAssembler::Emit() {
  if (!active_) return;
  active_ = false;
  AssembledScan& s = current_;
  s.partial = s.points_received < s.num_points_scan;
  if (s.partial) {
    ++counters_.partial_scans;
  } else {
    ++counters_.complete_scans;
  }
  // The scanner's clock went back: the old offsets are too small and the
  // minimum would keep them for a whole window.
  if (s.scan.stamp < last_emitted_stamp_) offset_window_.clear();
  last_emitted_stamp_ = s.scan.stamp;
  UpdateClockOffset(scan_offset_min_);
  s.host_minus_scanner = *std::min_element(offset_window_.begin(), offset_window_.end());
  have_last_scan_number_ = true;
  last_scan_number_ = s.scan_number;
  sink_(std::move(s));
  current_ = AssembledScan();
}

void ScanAssembler::Flush() { Emit(); }

}  // namespace reflo::live
