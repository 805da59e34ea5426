// A classic CAN 2.0A data frame as reflo sends and reads it, and the
// big-endian (Motorola, most significant byte first) field helpers every
// frame layout in this module uses.
#ifndef REFLO_CAN_CAN_FRAME_H_
#define REFLO_CAN_CAN_FRAME_H_

#include <array>
#include <cstdint>

namespace reflo::can {

constexpr uint32_t kMaxStandardId = 0x7FF;  // 11-bit identifiers only
constexpr int kMaxDlc = 8;

struct CanFrame {
  uint32_t id = 0;                      // 11-bit standard identifier (0..0x7FF)
  uint8_t dlc = 0;                      // number of data bytes (0..8)
  std::array<uint8_t, kMaxDlc> data{};  // bytes beyond dlc are zero

  bool operator==(const CanFrame& o) const { return id == o.id && dlc == o.dlc && data == o.data; }
  bool operator!=(const CanFrame& o) const { return !(*this == o); }
};

// Two's complement, most significant byte first (SORLA's wire order).
inline void PutInt32Be(int32_t value, uint8_t* out) {
  const uint32_t u = static_cast<uint32_t>(value);
  out[0] = static_cast<uint8_t>(u >> 24);
  out[1] = static_cast<uint8_t>(u >> 16);
  out[2] = static_cast<uint8_t>(u >> 8);
  out[3] = static_cast<uint8_t>(u);
}
inline void PutUint32Be(uint32_t u, uint8_t* out) { PutInt32Be(static_cast<int32_t>(u), out); }
inline uint32_t GetUint32Be(const uint8_t* in) {
  return (uint32_t{in[0]} << 24) | (uint32_t{in[1]} << 16) | (uint32_t{in[2]} << 8) | uint32_t{in[3]};
}
inline int32_t GetInt32Be(const uint8_t* in) { return static_cast<int32_t>(GetUint32Be(in)); }

// 24-bit two's complement, most significant byte first.
inline void PutInt24Be(int32_t value, uint8_t* out) {
  const uint32_t u = static_cast<uint32_t>(value);
  out[0] = static_cast<uint8_t>(u >> 16);
  out[1] = static_cast<uint8_t>(u >> 8);
  out[2] = static_cast<uint8_t>(u);
}
inline void PutUint24Be(uint32_t u, uint8_t* out) { PutInt24Be(static_cast<int32_t>(u), out); }
inline uint32_t GetUint24Be(const uint8_t* in) {
  return (uint32_t{in[0]} << 16) | (uint32_t{in[1]} << 8) | uint32_t{in[2]};
}
inline int32_t GetInt24Be(const uint8_t* in) {
  const uint32_t u = GetUint24Be(in);
  return (u & 0x800000u) ? static_cast<int32_t>(u) - 0x1000000 : static_cast<int32_t>(u);
}

inline void PutUint16Be(uint16_t u, uint8_t* out) {
  out[0] = static_cast<uint8_t>(u >> 8);
  out[1] = static_cast<uint8_t>(u);
}
inline void PutInt16Be(int16_t value, uint8_t* out) { PutUint16Be(static_cast<uint16_t>(value), out); }
inline uint16_t GetUint16Be(const uint8_t* in) {
  return static_cast<uint16_t>((uint16_t{in[0]} << 8) | uint16_t{in[1]});
}
inline int16_t GetInt16Be(const uint8_t* in) { return static_cast<int16_t>(GetUint16Be(in)); }

}  // namespace reflo::can

#endif  // REFLO_CAN_CAN_FRAME_H_
