#include "reflo/live/packet.h"

#include <cmath>
#include <cstring>

namespace reflo::live {
namespace {

// Little-endian field access by byte assembly: the u64 fields sit at
// unaligned offsets, so no cast of the buffer is ever made.
uint16_t Get16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
uint32_t Get32(const uint8_t* p) {
  return uint32_t{p[0]} | (uint32_t{p[1]} << 8) | (uint32_t{p[2]} << 16) | (uint32_t{p[3]} << 24);
}
uint64_t Get64(const uint8_t* p) { return uint64_t{Get32(p)} | (uint64_t{Get32(p + 4)} << 32); }
void Put16(uint16_t v, uint8_t* p) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
}
void Put32(uint32_t v, uint8_t* p) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}
void Put64(uint64_t v, uint8_t* p) {
  Put32(static_cast<uint32_t>(v), p);
  Put32(static_cast<uint32_t>(v >> 32), p + 4);
}

}  // namespace

int BytesPerPoint(PacketType type) { return type == PacketType::kB ? 6 : 4; }

bool IsKnownPacketType(uint16_t raw) { return raw >= 0x41 && raw <= 0x43; }

const char* ParseErrorName(ParseError e) {
  switch (e) {
    case ParseError::kOk: return "ok";
    case ParseError::kTooShort: return "too short";
    case ParseError::kBadMagic: return "bad magic";
    case ParseError::kBadType: return "unknown packet type";
    case ParseError::kBadHeaderSize: return "implausible header_size";
    case ParseError::kBadPacketSize: return "implausible packet_size";
    case ParseError::kTruncated: return "truncated";
    case ParseError::kBadPointCount: return "point count exceeds payload";
  }
  return "?";
}

double NtpToSeconds(uint64_t ntp) {
  return static_cast<double>(ntp >> 32) + static_cast<double>(ntp & 0xFFFFFFFFu) / 4294967296.0;
}

uint64_t SecondsToNtp(double seconds) {
  if (!(seconds > 0.0)) return 0;
  const double whole = std::floor(seconds);
  double frac = std::round((seconds - whole) * 4294967296.0);
  uint64_t hi = static_cast<uint64_t>(whole);
  if (frac >= 4294967296.0) {
    frac = 0.0;
    ++hi;
  }
  return (hi << 32) | static_cast<uint64_t>(frac);
}

ParseError ParsePacket(const uint8_t* data, size_t size, Packet* out) {
  if (size < static_cast<size_t>(kMinHeaderSize)) return ParseError::kTooShort;
  if (Get16(data) != kPacketMagic) return ParseError::kBadMagic;
  const uint16_t raw_type = Get16(data + 2);
  if (!IsKnownPacketType(raw_type)) return ParseError::kBadType;
  PacketHeader& h = out->header;
  h.type = static_cast<PacketType>(raw_type);
  h.packet_size = Get32(data + 4);
  h.header_size = Get16(data + 8);
  if (h.packet_size > kMaxPacketSize) return ParseError::kBadPacketSize;
  if (h.header_size < kMinHeaderSize || h.header_size > h.packet_size) return ParseError::kBadHeaderSize;
  if (size < h.packet_size) return ParseError::kTruncated;
  h.scan_number = Get16(data + 10);
  h.packet_number = Get16(data + 12);
  h.timestamp_raw = Get64(data + 14);
  h.timestamp_sync = Get64(data + 22);
  h.status_flags = Get32(data + 30);
  h.scan_frequency_mhz = Get32(data + 34);
  h.num_points_scan = Get16(data + 38);
  h.num_points_packet = Get16(data + 40);
  h.first_index = Get16(data + 42);
  h.first_angle = static_cast<int32_t>(Get32(data + 44));
  h.angular_increment = static_cast<int32_t>(Get32(data + 48));
  h.output_status = Get32(data + 52);
  h.field_status = Get32(data + 56);
  // Only fields below header_size exist in this packet.
  h.iq_timestamp_raw = h.header_size >= 68 ? Get64(data + 60) : 0;
  h.iq_timestamp_sync = h.header_size >= 76 ? Get64(data + 68) : 0;

  const int bpp = BytesPerPoint(h.type);
  const size_t payload = h.packet_size - h.header_size;
  if (static_cast<size_t>(h.num_points_packet) * bpp > payload) return ParseError::kBadPointCount;
  out->points.resize(h.num_points_packet);
  const uint8_t* p = data + h.header_size;
  for (int k = 0; k < h.num_points_packet; ++k, p += bpp) {
    PacketPoint& pt = out->points[k];
    switch (h.type) {
      case PacketType::kA:
        pt.distance_mm = Get32(p);
        pt.amplitude = 0;
        pt.valid = pt.distance_mm != kNoEchoAB;
        break;
      case PacketType::kB:
        pt.distance_mm = Get32(p);
        pt.amplitude = Get16(p + 4);
        pt.valid = pt.distance_mm != kNoEchoAB && pt.amplitude >= kMinValidAmplitude;
        break;
      case PacketType::kC: {
        const uint32_t word = Get32(p);
        pt.distance_mm = word & 0x000FFFFFu;
        pt.amplitude = static_cast<uint16_t>(word >> 20);
        pt.valid = pt.distance_mm != kNoEchoC && pt.amplitude >= kMinValidAmplitude;
        break;
      }
    }
  }
  return ParseError::kOk;
}

void EncodePacket(const PacketHeader& header, const PacketPoint* points, size_t num_points,
                  std::vector<uint8_t>* out) {
  const int hs = header.header_size < kMinHeaderSize ? kMinHeaderSize : header.header_size;
  const int bpp = BytesPerPoint(header.type);
  const size_t size = hs + num_points * bpp;
  out->assign(size, 0);
  uint8_t* d = out->data();
  Put16(kPacketMagic, d);
  Put16(static_cast<uint16_t>(header.type), d + 2);
  Put32(static_cast<uint32_t>(size), d + 4);
  Put16(static_cast<uint16_t>(hs), d + 8);
  Put16(header.scan_number, d + 10);
  Put16(header.packet_number, d + 12);
  Put64(header.timestamp_raw, d + 14);
  Put64(header.timestamp_sync, d + 22);
  Put32(header.status_flags, d + 30);
  Put32(header.scan_frequency_mhz, d + 34);
  Put16(header.num_points_scan, d + 38);
  Put16(static_cast<uint16_t>(num_points), d + 40);
  Put16(header.first_index, d + 42);
  Put32(static_cast<uint32_t>(header.first_angle), d + 44);
  Put32(static_cast<uint32_t>(header.angular_increment), d + 48);
  Put32(header.output_status, d + 52);
  Put32(header.field_status, d + 56);
  if (hs >= 76) {
    Put64(header.iq_timestamp_raw, d + 60);
    Put64(header.iq_timestamp_sync, d + 68);
  }
  uint8_t* p = d + hs;
  for (size_t k = 0; k < num_points; ++k, p += bpp) {
    const PacketPoint& pt = points[k];
    switch (header.type) {
      case PacketType::kA:
        Put32(pt.valid ? pt.distance_mm : kNoEchoAB, p);
        break;
      case PacketType::kB:
        Put32(pt.valid ? pt.distance_mm : kNoEchoAB, p);
        Put16(pt.amplitude, p + 4);
        break;
      case PacketType::kC: {
        const uint32_t dist = pt.valid ? (pt.distance_mm & 0x000FFFFFu) : kNoEchoC;
        const uint32_t amp = pt.amplitude > 4095 ? 4095u : pt.amplitude;
        Put32(dist | (amp << 20), p);
        break;
      }
    }
  }
}

}  // namespace reflo::live
