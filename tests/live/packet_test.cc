#include "reflo/live/packet.h"

#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "reflo/live/status_flags.h"

namespace reflo::live {
namespace {

// The first bytes of pf_driver's real type-C capture (r2000-protocol.md section 4),
// completed to a 76-byte header with the field values the reference decodes, and
// the first point 8b02f015.
std::vector<uint8_t> RealDumpPacket() {
  std::vector<uint8_t> b = {0x5c, 0xa2, 0x43, 0x00, 0x7c, 0x05, 0x00, 0x00, 0x4c, 0x00, 0x00, 0x00, 0x01, 0x00,
                            0x01, 0xe5, 0xdd, 0x8d, 0x1f, 0x16, 0x00, 0x00};
  b.resize(1404, 0);
  auto put16 = [&](int off, uint16_t v) { b[off] = v & 0xFF; b[off + 1] = v >> 8; };
  auto put32 = [&](int off, uint32_t v) { for (int i = 0; i < 4; ++i) b[off + i] = (v >> (8 * i)) & 0xFF; };
  put32(34, 40000);               // scan_frequency, mHz
  put16(38, 5040);                // num_points_scan
  put16(40, 332);                 // num_points_packet
  put16(42, 0);                   // first_index
  put32(44, static_cast<uint32_t>(-1800000));
  put32(48, 714);
  const uint8_t point[4] = {0x8b, 0x02, 0xf0, 0x15};
  for (int i = 0; i < 4; ++i) b[76 + i] = point[i];
  return b;
}

TEST(PacketTest, DecodesTheRealDumpVector) {
  const std::vector<uint8_t> b = RealDumpPacket();
  Packet p;
  ASSERT_EQ(ParsePacket(b.data(), b.size(), &p), ParseError::kOk);
  EXPECT_EQ(p.header.type, PacketType::kC);
  EXPECT_EQ(p.header.packet_size, 1404u);
  EXPECT_EQ(p.header.header_size, 76);
  EXPECT_EQ(p.header.scan_number, 0);
  EXPECT_EQ(p.header.packet_number, 1);
  EXPECT_EQ(p.header.timestamp_raw >> 32, 5663u);
  EXPECT_NEAR(NtpToSeconds(p.header.timestamp_raw) - 5663.0, 0.554, 0.001);
  EXPECT_EQ(p.header.timestamp_sync, 0u);
  EXPECT_EQ(p.header.scan_frequency_mhz, 40000u);
  EXPECT_EQ(p.header.num_points_scan, 5040);
  EXPECT_EQ(p.header.num_points_packet, 332);
  EXPECT_EQ(p.header.first_angle, -1800000);
  EXPECT_EQ(p.header.angular_increment, 714);
  ASSERT_EQ(p.points.size(), 332u);
  EXPECT_EQ(p.points[0].distance_mm, 651u);
  EXPECT_EQ(p.points[0].amplitude, 351);
  EXPECT_TRUE(p.points[0].valid);
  // The zero padding of the synthetic rest: distance 0 amplitude 0 is below 32: no return.
  EXPECT_FALSE(p.points[1].valid);
}

PacketHeader SampleHeader(PacketType type, int header_size) {
  PacketHeader h;
  h.type = type;
  h.header_size = static_cast<uint16_t>(header_size);
  h.scan_number = 65535;
  h.packet_number = 3;
  h.timestamp_raw = SecondsToNtp(1700000000.123456);
  h.timestamp_sync = SecondsToNtp(1700000001.5);
  h.status_flags = 0x40000012;
  h.scan_frequency_mhz = 20000;
  h.num_points_scan = 1440;
  h.first_index = 664;
  h.first_angle = -1800000 + 664 * 2500;
  h.angular_increment = 2500;
  h.output_status = 7;
  h.field_status = 9;
  h.iq_timestamp_raw = 0x0102030405060708ull;
  h.iq_timestamp_sync = 0x1112131415161718ull;
  return h;
}

std::vector<PacketPoint> SamplePoints(int n) {
  std::vector<PacketPoint> pts(n);
  for (int i = 0; i < n; ++i) {
    pts[i].valid = i % 7 != 3;
    pts[i].distance_mm = pts[i].valid ? 100 + 37 * i : 0;
    pts[i].amplitude = static_cast<uint16_t>(pts[i].valid ? 32 + (i * 97) % 4064 : 0);
  }
  return pts;
}

class RoundTrip : public ::testing::TestWithParam<std::tuple<PacketType, int>> {};

TEST_P(RoundTrip, EncodeThenParseGivesTheSameFieldsAndPoints) {
  const auto [type, hs] = GetParam();
  const PacketHeader h = SampleHeader(type, hs);
  const std::vector<PacketPoint> pts = SamplePoints(300);
  std::vector<uint8_t> bytes;
  EncodePacket(h, pts.data(), pts.size(), &bytes);
  ASSERT_EQ(bytes.size(), static_cast<size_t>(hs + 300 * BytesPerPoint(type)));
  Packet p;
  ASSERT_EQ(ParsePacket(bytes.data(), bytes.size(), &p), ParseError::kOk);
  EXPECT_EQ(p.header.header_size, hs);
  EXPECT_EQ(p.header.scan_number, 65535);
  EXPECT_EQ(p.header.packet_number, 3);
  EXPECT_EQ(p.header.timestamp_raw, h.timestamp_raw);
  EXPECT_EQ(p.header.timestamp_sync, h.timestamp_sync);
  EXPECT_EQ(p.header.status_flags, h.status_flags);
  EXPECT_EQ(p.header.first_index, 664);
  EXPECT_EQ(p.header.first_angle, h.first_angle);
  EXPECT_EQ(p.header.output_status, 7u);
  EXPECT_EQ(p.header.field_status, 9u);
  // Fields beyond header_size do not exist in a 60-byte header.
  EXPECT_EQ(p.header.iq_timestamp_raw, hs >= 76 ? h.iq_timestamp_raw : 0u);
  ASSERT_EQ(p.points.size(), 300u);
  for (int i = 0; i < 300; ++i) {
    EXPECT_EQ(p.points[i].valid, pts[i].valid) << i;
    if (!pts[i].valid) continue;
    EXPECT_EQ(p.points[i].distance_mm, pts[i].distance_mm) << i;
    EXPECT_EQ(p.points[i].amplitude, type == PacketType::kA ? 0 : pts[i].amplitude) << i;
  }
}

INSTANTIATE_TEST_SUITE_P(AllTypesBothHeaders, RoundTrip,
                         ::testing::Combine(::testing::Values(PacketType::kA, PacketType::kB, PacketType::kC),
                                            ::testing::Values(60, 76, 79)));

TEST(PacketTest, NtpConversionRoundTrips) {
  for (double t : {0.5, 5663.554, 1700000000.049965, 4294967295.999}) {
    EXPECT_NEAR(NtpToSeconds(SecondsToNtp(t)), t, 1e-6) << t;
  }
  EXPECT_EQ(SecondsToNtp(-1.0), 0u);
}

TEST(PacketTest, InvalidPointsAreNoReturn) {
  PacketHeader h = SampleHeader(PacketType::kC, 76);
  std::vector<PacketPoint> pts(3);
  pts[0] = {1000, 31, true};   // amplitude below 32
  pts[1] = {1000, 4095, false};  // 0xFFFFF on the wire
  pts[2] = {1000, 32, true};
  std::vector<uint8_t> bytes;
  EncodePacket(h, pts.data(), pts.size(), &bytes);
  Packet p;
  ASSERT_EQ(ParsePacket(bytes.data(), bytes.size(), &p), ParseError::kOk);
  EXPECT_FALSE(p.points[0].valid);
  EXPECT_FALSE(p.points[1].valid);
  EXPECT_EQ(p.points[1].distance_mm, kNoEchoC);
  EXPECT_TRUE(p.points[2].valid);
}

TEST(PacketTest, RejectsImplausibleHeaders) {
  const PacketHeader h = SampleHeader(PacketType::kC, 76);
  const std::vector<PacketPoint> pts = SamplePoints(10);
  std::vector<uint8_t> good;
  EncodePacket(h, pts.data(), pts.size(), &good);
  Packet p;
  auto with = [&](int off, uint8_t v) {
    std::vector<uint8_t> b = good;
    b[off] = v;
    return ParsePacket(b.data(), b.size(), &p);
  };
  EXPECT_EQ(with(0, 0x00), ParseError::kBadMagic);
  EXPECT_EQ(with(2, 0x44), ParseError::kBadType);
  EXPECT_EQ(with(8, 59), ParseError::kBadHeaderSize);            // header_size < 60
  EXPECT_EQ(with(8, 200), ParseError::kBadHeaderSize);           // > packet_size (116)
  EXPECT_EQ(with(6, 0x01), ParseError::kBadPacketSize);          // packet_size > 65535
  EXPECT_EQ(with(40, 11), ParseError::kBadPointCount);           // 11 points in a 10-point payload
  EXPECT_EQ(ParsePacket(good.data(), good.size() - 1, &p), ParseError::kTruncated);
  EXPECT_EQ(ParsePacket(good.data(), 59, &p), ParseError::kTooShort);
}

// Random truncations and byte corruptions never crash or read out of bounds
// (run under ASan in CI), and what parses is self-consistent.
TEST(PacketTest, FuzzedInputNeverCrashes) {
  const PacketHeader h = SampleHeader(PacketType::kC, 76);
  const std::vector<PacketPoint> pts = SamplePoints(332);
  std::vector<uint8_t> good;
  EncodePacket(h, pts.data(), pts.size(), &good);
  std::mt19937 rng(7);
  Packet p;
  int ok = 0;
  for (int iter = 0; iter < 20000; ++iter) {
    std::vector<uint8_t> b = good;
    const int flips = 1 + static_cast<int>(rng() % 8);
    for (int i = 0; i < flips; ++i) b[rng() % 80] = static_cast<uint8_t>(rng());
    b.resize(rng() % (good.size() + 1));
    // Copy into an exactly sized heap buffer so ASan catches any overread.
    std::unique_ptr<uint8_t[]> exact(new uint8_t[b.size() + 1]);
    std::copy(b.begin(), b.end(), exact.get());
    if (ParsePacket(exact.get(), b.size(), &p) == ParseError::kOk) {
      ++ok;
      EXPECT_LE(p.header.packet_size, b.size());
      EXPECT_GE(p.header.header_size, 60);
      EXPECT_LE(p.header.num_points_packet * BytesPerPoint(p.header.type) + p.header.header_size,
                static_cast<int>(p.header.packet_size));
    }
  }
  EXPECT_GT(ok, 0);  // some survive (flips in unchecked fields)
}

TEST(StatusFlagsTest, DecodesActions) {
  EXPECT_EQ(DiagnoseStatusFlags(0).action, FlagAction::kUse);
  EXPECT_EQ(DiagnoseStatusFlags(kFlagSkippedPackets).action, FlagAction::kLog);
  EXPECT_TRUE(DiagnoseStatusFlags(kFlagSkippedPackets).skipped_packets);
  EXPECT_EQ(DiagnoseStatusFlags(kFlagInvalidData).action, FlagAction::kDrop);
  EXPECT_EQ(DiagnoseStatusFlags(kFlagUnstableRotation | (1u << 16)).action, FlagAction::kDrop);
  EXPECT_EQ(DiagnoseStatusFlags(1u << 20).action, FlagAction::kDegrade);
  EXPECT_EQ(DiagnoseStatusFlags(kFlagDeviceDefect | kFlagNewSettings).action, FlagAction::kDefect);
  const FlagDiagnosis d = DiagnoseStatusFlags(kFlagNewSettings | (1u << 11));
  EXPECT_TRUE(d.new_settings);
  EXPECT_EQ(d.text, "new_settings,high_temperature_warning");
  EXPECT_NE(DiagnoseStatusFlags(1u << 25).text.find("unknown_bits"), std::string::npos);
}

}  // namespace
}  // namespace reflo::live
