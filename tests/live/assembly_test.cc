#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "reflo/core/pose2.h"
#include "reflo/live/packet.h"
#include "reflo/live/scan_assembler.h"
#include "reflo/live/stream_reassembler.h"

namespace reflo::live {
namespace {

constexpr int kPoints = 1440;

// The packets of one 1440-point, 20 Hz type-C scan starting at -180 deg.
std::vector<std::vector<uint8_t>> ScanPackets(uint16_t scan_number, double stamp, int header_size = 76) {
  const int per = (1404 - header_size) / 4;
  std::vector<std::vector<uint8_t>> out;
  PacketHeader h;
  h.header_size = static_cast<uint16_t>(header_size);
  h.scan_number = scan_number;
  h.scan_frequency_mhz = 20000;
  h.num_points_scan = kPoints;
  h.angular_increment = 2500;
  const double dt = 0.05 / kPoints;
  uint16_t number = 1;
  for (int first = 0; first < kPoints; first += per) {
    const int n = std::min(per, kPoints - first);
    std::vector<PacketPoint> pts(n);
    for (int k = 0; k < n; ++k) {
      const int i = first + k;
      pts[k].valid = i % 11 != 0;
      pts[k].distance_mm = 1000 + i + scan_number % 100;
      pts[k].amplitude = static_cast<uint16_t>(100 + i % 3000);
    }
    h.packet_number = number++;
    h.first_index = static_cast<uint16_t>(first);
    h.first_angle = -1800000 + first * 2500;
    h.timestamp_raw = SecondsToNtp(stamp + first * dt);
    out.emplace_back();
    EncodePacket(h, pts.data(), pts.size(), &out.back());
  }
  return out;
}

struct Collector {
  std::vector<AssembledScan> scans;
  ScanAssembler assembler{[this](AssembledScan&& s) { scans.push_back(std::move(s)); }};
  void Add(const std::vector<uint8_t>& bytes) {
    Packet p;
    ASSERT_EQ(ParsePacket(bytes.data(), bytes.size(), &p), ParseError::kOk);
    assembler.Add(p, 0.0, 0.0);
  }
};

TEST(ScanAssemblerTest, CompleteScanHasBeamsAnglesAndTimes) {
  Collector c;
  for (const auto& b : ScanPackets(7, 5663.5)) c.Add(b);
  ASSERT_EQ(c.scans.size(), 1u);  // delivered on its last packet, without waiting for the next scan
  const AssembledScan& s = c.scans[0];
  EXPECT_FALSE(s.partial);
  EXPECT_EQ(s.packets, 5);
  EXPECT_EQ(s.scan_number, 7);
  ASSERT_EQ(s.scan.size(), kPoints);
  EXPECT_NEAR(s.scan.angle_min, -kPi, 1e-9);  // -180 deg normalised into (-pi, pi]
  EXPECT_NEAR(s.scan.angle_increment, DegToRad(0.25), 1e-12);
  EXPECT_NEAR(s.scan.time_increment, 1.0 / 28800.0, 1e-12);
  EXPECT_NEAR(s.scan.stamp, 5663.5, 1e-6);
  EXPECT_NEAR(s.scan.EndTime(), 5663.5 + 1439.0 / 28800.0, 1e-6);
  EXPECT_DOUBLE_EQ(s.scan.ranges[0], 0.0);  // i % 11 == 0: no echo
  EXPECT_DOUBLE_EQ(s.scan.ranges[1], (1000 + 1 + 7) / 1000.0);
  EXPECT_DOUBLE_EQ(s.scan.intensities[1], 101);
  EXPECT_EQ(c.assembler.counters().complete_scans, 1u);
}

TEST(ScanAssemblerTest, DroppedPacketGivesAPartialScanWithNoReturnBeams) {
  Collector c;
  auto a = ScanPackets(1, 10.0);
  auto b = ScanPackets(2, 10.05);
  for (size_t i = 0; i < a.size(); ++i) {
    if (i != 2) c.Add(a[i]);
  }
  for (const auto& p : b) c.Add(p);
  ASSERT_EQ(c.scans.size(), 2u);
  EXPECT_TRUE(c.scans[0].partial);
  EXPECT_EQ(c.scans[0].missing_packets, 1);
  EXPECT_EQ(c.scans[0].points_received, kPoints - 332);
  for (int i = 664; i < 996; ++i) ASSERT_EQ(c.scans[0].scan.ranges[i], 0.0) << i;
  EXPECT_FALSE(c.scans[1].partial);
  EXPECT_EQ(c.assembler.counters().missing_packets, 1u);
  EXPECT_EQ(c.assembler.counters().partial_scans, 1u);
}

TEST(ScanAssemblerTest, LostFirstAndLastPacketsStillGiveTheRightStamp) {
  Collector c;
  auto a = ScanPackets(1, 10.0);
  auto b = ScanPackets(2, 10.05);
  for (size_t i = 1; i + 1 < a.size(); ++i) c.Add(a[i]);
  c.Add(b[0]);  // the next scan's start ends the first one, never splices
  ASSERT_EQ(c.scans.size(), 1u);
  EXPECT_TRUE(c.scans[0].partial);
  EXPECT_NEAR(c.scans[0].scan.stamp, 10.0, 1e-6);
  EXPECT_EQ(c.scans[0].scan_number, 1);
  c.assembler.Flush();
  ASSERT_EQ(c.scans.size(), 2u);
  EXPECT_EQ(c.scans[1].scan_number, 2);
  EXPECT_EQ(c.scans[1].points_received, 332);
}

TEST(ScanAssemblerTest, ReorderedPacketIsRejected) {
  Collector c;
  auto a = ScanPackets(1, 10.0);
  c.Add(a[0]);
  c.Add(a[2]);
  c.Add(a[1]);  // late: rejected
  c.Add(a[3]);
  c.Add(a[4]);
  ASSERT_EQ(c.scans.size(), 1u);
  EXPECT_TRUE(c.scans[0].partial);
  EXPECT_EQ(c.assembler.counters().out_of_order, 1u);
  // A late packet of a scan already delivered does not open a new scan.
  c.Add(a[3]);
  c.assembler.Flush();
  EXPECT_EQ(c.scans.size(), 1u);
  EXPECT_EQ(c.assembler.counters().out_of_order, 2u);
}

TEST(ScanAssemblerTest, ScanNumberWrapIsContinuousAndJumpsAreCounted) {
  Collector c;
  double t = 0.0;
  for (uint16_t n : {65534, 65535, 0, 1}) {
    for (const auto& p : ScanPackets(n, t)) c.Add(p);
    t += 0.05;
  }
  EXPECT_EQ(c.scans.size(), 4u);
  EXPECT_EQ(c.assembler.counters().skipped_scans, 0u);
  for (const auto& p : ScanPackets(5, t)) c.Add(p);
  EXPECT_EQ(c.assembler.counters().skipped_scans, 3u);
}

TEST(ScanAssemblerTest, InconsistentGeometryIsRejected) {
  Collector c;
  auto a = ScanPackets(1, 10.0);
  c.Add(a[0]);
  Packet p;
  ASSERT_EQ(ParsePacket(a[1].data(), a[1].size(), &p), ParseError::kOk);
  p.header.angular_increment = 2000;
  c.assembler.Add(p, 0, 0);
  p.header.angular_increment = 2500;
  p.header.first_index = 1400;  // 1400 + 332 > 1440
  c.assembler.Add(p, 0, 0);
  EXPECT_EQ(c.assembler.counters().inconsistent, 2u);
}

TEST(ScanAssemblerTest, MorePointsThanAnyR2000SendsIsRejected) {
  // A whole scan in one packet, first with the UHD's 25,200 points, then with
  // one more: only the first is a scan.
  for (const int points : {kMaxPointsPerScan, kMaxPointsPerScan + 1}) {
    PacketHeader h;
    h.scan_number = 3;
    h.packet_number = 1;
    h.scan_frequency_mhz = 10000;
    h.num_points_scan = static_cast<uint16_t>(points);
    h.angular_increment = 3600000 / kMaxPointsPerScan;
    h.first_angle = -1800000;
    const std::vector<PacketPoint> pts(2);
    std::vector<uint8_t> bytes;
    EncodePacket(h, pts.data(), pts.size(), &bytes);
    Collector c;
    c.Add(bytes);
    c.assembler.Flush();
    const bool accepted = points <= kMaxPointsPerScan;
    ASSERT_EQ(c.scans.size(), accepted ? 1u : 0u) << points;
    EXPECT_EQ(c.assembler.counters().inconsistent, accepted ? 0u : 1u) << points;
    if (accepted) EXPECT_EQ(c.scans[0].scan.ranges.size(), static_cast<size_t>(points));
  }
}

TEST(ScanAssemblerTest, HeaderSizes60And76GiveIdenticalScans) {
  Collector c60, c76;
  for (const auto& p : ScanPackets(3, 1.0, 60)) c60.Add(p);
  for (const auto& p : ScanPackets(3, 1.0, 76)) c76.Add(p);
  ASSERT_EQ(c60.scans.size(), 1u);
  ASSERT_EQ(c76.scans.size(), 1u);
  EXPECT_EQ(c60.scans[0].scan.ranges, c76.scans[0].scan.ranges);
  EXPECT_EQ(c60.scans[0].scan.intensities, c76.scans[0].scan.intensities);
  EXPECT_NEAR(c60.scans[0].scan.stamp, c76.scans[0].scan.stamp, 1e-9);
}

std::vector<uint8_t> Concat(const std::vector<std::vector<uint8_t>>& parts) {
  std::vector<uint8_t> out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

std::vector<AssembledScan> Reassemble(const std::vector<uint8_t>& stream, const std::vector<size_t>& cuts,
                                      StreamCounters* counters = nullptr) {
  StreamReassembler r;
  Collector c;
  Packet p;
  size_t prev = 0;
  std::vector<size_t> all = cuts;
  all.push_back(stream.size());
  for (size_t cut : all) {
    r.Feed(stream.data() + prev, cut - prev);
    prev = cut;
    while (r.Next(&p)) c.assembler.Add(p, 0, 0);
  }
  c.assembler.Flush();
  if (counters != nullptr) *counters = r.counters();
  return c.scans;
}

TEST(StreamReassemblerTest, IdenticalScansWhateverTheChunking) {
  auto a = ScanPackets(1, 1.0);
  const std::vector<uint8_t> stream = Concat({a[0], a[1]});
  const auto reference = Reassemble(stream, {});
  ASSERT_EQ(reference.size(), 1u);
  // Every split point, including inside the header.
  for (size_t cut = 1; cut < stream.size(); ++cut) {
    const auto scans = Reassemble(stream, {cut});
    ASSERT_EQ(scans.size(), 1u) << cut;
    ASSERT_EQ(scans[0].scan.ranges, reference[0].scan.ranges) << cut;
  }
  // Byte by byte.
  std::vector<size_t> cuts;
  for (size_t i = 1; i < stream.size(); ++i) cuts.push_back(i);
  const auto bytewise = Reassemble(stream, cuts);
  ASSERT_EQ(bytewise.size(), 1u);
  EXPECT_EQ(bytewise[0].scan.ranges, reference[0].scan.ranges);
}

TEST(StreamReassemblerTest, ResynchronisesAfterGarbageAndBadMagic) {
  auto a = ScanPackets(1, 1.0);
  std::vector<uint8_t> garbage = {0x5C, 0xA2, 0x43, 0x00, 0xFF, 0xFF, 0xFF, 0x00, 0x01, 0x02, 0x5C, 0x13, 0x00};
  std::vector<uint8_t> corrupted = a[2];
  corrupted[0] = 0;
  corrupted[1] = 0;
  const std::vector<uint8_t> stream = Concat({garbage, a[0], a[1], corrupted, a[3], garbage, a[4]});
  StreamCounters counters;
  const auto scans = Reassemble(stream, {5, 700, 2900}, &counters);
  ASSERT_EQ(scans.size(), 1u);
  EXPECT_TRUE(scans[0].partial);
  EXPECT_EQ(scans[0].packets, 4);
  EXPECT_EQ(counters.packets, 4u);
  EXPECT_GE(counters.resyncs, 3u);
}

TEST(StreamReassemblerTest, FuzzedStreamNeverCrashes) {
  std::vector<std::vector<uint8_t>> parts;
  for (int s = 0; s < 4; ++s) {
    for (auto& p : ScanPackets(static_cast<uint16_t>(s), s * 0.05)) parts.push_back(std::move(p));
  }
  const std::vector<uint8_t> clean = Concat(parts);
  std::mt19937 rng(11);
  for (int iter = 0; iter < 300; ++iter) {
    std::vector<uint8_t> s = clean;
    for (int i = 0; i < 40; ++i) s[rng() % s.size()] = static_cast<uint8_t>(rng());
    std::vector<size_t> cuts;
    for (size_t c = rng() % 2000; c < s.size(); c += 1 + rng() % 3000) cuts.push_back(c);
    const auto scans = Reassemble(s, cuts);
    for (const auto& sc : scans) {
      ASSERT_EQ(sc.scan.size(), sc.num_points_scan);
      ASSERT_LE(sc.points_received, sc.num_points_scan);
    }
  }
}

}  // namespace
}  // namespace reflo::live
