// PFSDP scan-data packets of the Pepperl+Fuchs R2000 (r2000-protocol.md
// section 4): types A, B and C, the payload found at header_size (60- and
// 76-byte headers both occur). Fields are assembled from bytes, never read
// through a cast of a packed struct.
#ifndef REFLO_LIVE_PACKET_H_
#define REFLO_LIVE_PACKET_H_

#include <cstddef>
#include <cstdint>
#include <vector>

namespace reflo::live {

constexpr uint16_t kPacketMagic = 0xA25C;      // bytes 5C A2
constexpr int kMinHeaderSize = 60;             // older firmware
constexpr int kLongHeaderSize = 76;            // newer firmware
constexpr uint32_t kMaxPacketSize = 65535;     // larger packet_size values are implausible
constexpr uint16_t kMinValidAmplitude = 32;    // below: error / undefined (no return)
constexpr uint32_t kNoEchoC = 0xFFFFF;         // type C distance of "no echo"
constexpr uint32_t kNoEchoAB = 0xFFFFFFFF;     // type A/B distance of "no echo"

enum class PacketType : uint16_t { kA = 0x41, kB = 0x42, kC = 0x43 };

// Bytes per point of a packet type.
int BytesPerPoint(PacketType type);
// True for 0x41..0x43.
bool IsKnownPacketType(uint16_t raw);

struct PacketHeader {
  PacketType type = PacketType::kC;
  uint32_t packet_size = 0;        // header + payload, bytes
  uint16_t header_size = kLongHeaderSize;
  uint16_t scan_number = 0;        // wraps at 65536
  uint16_t packet_number = 1;      // starts at 1 within a scan
  uint64_t timestamp_raw = 0;      // NTP 32.32, scanner clock, first point of the packet
  uint64_t timestamp_sync = 0;     // NTP 32.32, 0 when unavailable
  uint32_t status_flags = 0;       // status_flags.h
  uint32_t scan_frequency_mhz = 0; // mHz
  uint16_t num_points_scan = 0;
  uint16_t num_points_packet = 0;
  uint16_t first_index = 0;
  int32_t first_angle = 0;         // 1/10000 deg
  int32_t angular_increment = 0;   // 1/10000 deg, negative for CW
  uint32_t output_status = 0;      // 60-byte header: output_status; 76: iq_input
  uint32_t field_status = 0;       // 60-byte header: field_status; 76: iq_overload
  uint64_t iq_timestamp_raw = 0;   // 76-byte header only
  uint64_t iq_timestamp_sync = 0;  // 76-byte header only
};

struct PacketPoint {
  uint32_t distance_mm = 0;
  uint16_t amplitude = 0;  // 0 for type A
  bool valid = false;      // echo present and (types B, C) amplitude >= 32
};

struct Packet {
  PacketHeader header;
  std::vector<PacketPoint> points;  // num_points_packet entries
};

enum class ParseError {
  kOk = 0,
  kTooShort,        // fewer bytes than a minimal header
  kBadMagic,
  kBadType,
  kBadHeaderSize,   // header_size < 60 or > packet_size
  kBadPacketSize,   // packet_size > 65535 or < header_size
  kTruncated,       // fewer bytes than packet_size
  kBadPointCount,   // num_points_packet * bytes_per_point > payload
};
const char* ParseErrorName(ParseError e);

// NTP 32.32 -> seconds (high word) + fraction / 2^32, no epoch shift.
double NtpToSeconds(uint64_t ntp);
uint64_t SecondsToNtp(double seconds);

// Reads a packet from exactly `size` bytes or more (extra bytes are ignored;
// packet_size decides). `out` reuses its buffers. Never reads past `size`.
ParseError ParsePacket(const uint8_t* data, size_t size, Packet* out);

// Writes the header (header.header_size bytes: 60, 76, or larger with zero
// padding) and the points; sets packet_size and num_points_packet from the
// arguments. The inverse of ParsePacket.
void EncodePacket(const PacketHeader& header, const PacketPoint* points, size_t num_points,
                  std::vector<uint8_t>* out);

}  // namespace reflo::live

#endif  // REFLO_LIVE_PACKET_H_
