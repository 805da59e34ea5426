#include "reflo/can/sorla_frames.h"

#include <gtest/gtest.h>

#include "test_util.h"

namespace reflo::can {
namespace {

using testing::Frame;

TEST(SorlaFramesTest, PdfWorkedExampleCycle0) {
  SorlaStatus s;
  s.nav_status = 2;
  EXPECT_EQ(EncodeStatusFrame(s), Frame(0x260, {1, 5, 1, 2}));
  SorlaPosition p;
  p.x_mm = 5275;
  p.y_mm = -117;
  EXPECT_EQ(EncodePositionFrame(p), Frame(0x245, {0xFF, 0xFF, 0xFF, 0x8B, 0x00, 0x00, 0x14, 0x9B}));
  EXPECT_EQ(EncodeHeadingFrame(-302, HeadingFormat::kFourBytes, 99), Frame(0x244, {0xFF, 0xFF, 0xFE, 0xD2}));
}

TEST(SorlaFramesTest, PdfByteOrderExample) {
  // The V6 PDF's own example: X = 523, Y = 9 -> 00 00 00 09 00 00 02 0b.
  SorlaPosition p;
  p.x_mm = 523;
  p.y_mm = 9;
  EXPECT_EQ(EncodePositionFrame(p), Frame(0x245, {0, 0, 0, 9, 0, 0, 2, 0x0B}));
}

TEST(SorlaFramesTest, AnalyserCaptureEightByteHeading) {
  // Test report Fig. 22 (sorla-can-protocol.md section 9).
  SorlaStatus s;
  ASSERT_EQ(DecodeStatusFrame(Frame(0x260, {0x01, 0x05, 0x01, 0x02}), &s), FrameCheck::kOk);
  EXPECT_EQ(s.output_mode, 1);
  EXPECT_EQ(s.device_id, 5);
  EXPECT_EQ(s.settings, 1);
  EXPECT_EQ(s.nav_status, 2);

  SorlaPosition p;
  ASSERT_EQ(DecodePositionFrame(Frame(0x245, {0xFF, 0xFF, 0xFF, 0xEB, 0xFF, 0xFF, 0xFF, 0x6E}), &p),
            FrameCheck::kOk);
  EXPECT_EQ(p.y_mm, -21);
  EXPECT_EQ(p.x_mm, -146);
  SorlaHeading h;
  const CanFrame heading = Frame(0x244, {0xFF, 0xFF, 0xFF, 0x60, 0x00, 0x00, 0x00, 0x39});
  ASSERT_EQ(DecodeHeadingFrame(heading, &h), FrameCheck::kOk);
  EXPECT_EQ(h.theta_cdeg, -160);
  EXPECT_TRUE(h.has_counter);
  EXPECT_EQ(h.counter, 57u);
  EXPECT_EQ(EncodeHeadingFrame(-160, HeadingFormat::kEightBytesWithCounter, 57), heading);

  ASSERT_EQ(DecodePositionFrame(Frame(0x245, {0xFF, 0xFF, 0xFF, 0xE8, 0xFF, 0xFF, 0xFF, 0x6B}), &p),
            FrameCheck::kOk);
  EXPECT_EQ(p.y_mm, -24);
  EXPECT_EQ(p.x_mm, -149);
  ASSERT_EQ(DecodeHeadingFrame(Frame(0x244, {0xFF, 0xFF, 0xFF, 0x61, 0x00, 0x00, 0x00, 0x3A}), &h),
            FrameCheck::kOk);
  EXPECT_EQ(h.theta_cdeg, -159);
  EXPECT_EQ(h.counter, 58u);

  // CANTest window (decimal), test report Fig. 21.
  ASSERT_EQ(DecodePositionFrame(Frame(0x245, {255, 255, 255, 155, 0, 0, 19, 29}), &p), FrameCheck::kOk);
  EXPECT_EQ(p.y_mm, -101);
  EXPECT_EQ(p.x_mm, 4893);
  ASSERT_EQ(DecodeHeadingFrame(Frame(0x244, {255, 255, 254, 245, 0, 0, 0, 128}), &h), FrameCheck::kOk);
  EXPECT_EQ(h.theta_cdeg, -267);
  EXPECT_EQ(h.counter, 128u);
  // User guide Fig. 21 test frame.
  ASSERT_EQ(DecodePositionFrame(Frame(0x245, {0xFF, 0xFE, 0x79, 0x62, 0x00, 0x0F, 0xFF, 0xC0}), &p),
            FrameCheck::kOk);
  EXPECT_EQ(p.y_mm, -99998);
  EXPECT_EQ(p.x_mm, 1048512);
}

TEST(SorlaFramesTest, CounterIsBigEndianUint32) {
  EXPECT_EQ(EncodeHeadingFrame(0, HeadingFormat::kEightBytesWithCounter, 0xA1B2C3D4u),
            Frame(0x244, {0, 0, 0, 0, 0xA1, 0xB2, 0xC3, 0xD4}));
  SorlaHeading h;
  ASSERT_EQ(DecodeHeadingFrame(Frame(0x244, {0, 0, 0, 1, 0xFF, 0xFF, 0xFF, 0xFF}), &h), FrameCheck::kOk);
  EXPECT_EQ(h.counter, 0xFFFFFFFFu);
}

TEST(SorlaFramesTest, Int32Extremes) {
  SorlaPosition p;
  p.x_mm = INT32_MIN;
  p.y_mm = INT32_MAX;
  const CanFrame f = EncodePositionFrame(p);
  EXPECT_EQ(f, Frame(0x245, {0x7F, 0xFF, 0xFF, 0xFF, 0x80, 0, 0, 0}));
  SorlaPosition back;
  ASSERT_EQ(DecodePositionFrame(f, &back), FrameCheck::kOk);
  EXPECT_EQ(back.x_mm, INT32_MIN);
  EXPECT_EQ(back.y_mm, INT32_MAX);
}

TEST(SorlaFramesTest, BadFramesAreRejectedWithAReason) {
  SorlaStatus s;
  SorlaPosition p;
  SorlaHeading h;
  EXPECT_EQ(DecodeStatusFrame(Frame(0x608, {1, 5, 1, 2}), &s), FrameCheck::kWrongId);  // the PDF's "0x608"
  EXPECT_EQ(DecodeStatusFrame(Frame(0x260, {1, 5, 1}), &s), FrameCheck::kWrongDlc);
  EXPECT_EQ(DecodeStatusFrame(Frame(0x260, {1, 5, 1, 2, 0}), &s), FrameCheck::kWrongDlc);
  EXPECT_EQ(DecodeStatusFrame(Frame(0x260, {1, 5, 1, 6}), &s), FrameCheck::kOutOfRange);
  EXPECT_EQ(DecodePositionFrame(Frame(0x245, {0, 0, 0, 0}), &p), FrameCheck::kWrongDlc);
  EXPECT_EQ(DecodePositionFrame(Frame(0x244, {0, 0, 0, 0, 0, 0, 0, 0}), &p), FrameCheck::kWrongId);
  EXPECT_EQ(DecodeHeadingFrame(Frame(0x244, {0, 0, 0}), &h), FrameCheck::kWrongDlc);
  EXPECT_EQ(DecodeHeadingFrame(Frame(0x244, {0, 0, 0, 0, 0, 0}), &h), FrameCheck::kWrongDlc);
  EXPECT_EQ(DecodeHeadingFrame(Frame(0x244, {0, 0, 0x46, 0x51}), &h), FrameCheck::kOutOfRange);  // 18001
  EXPECT_EQ(DecodeHeadingFrame(Frame(0x244, {0xFF, 0xFF, 0xB9, 0xAF}), &h),
            FrameCheck::kOutOfRange);  // -18001
  ASSERT_EQ(DecodeHeadingFrame(Frame(0x244, {0, 0, 0x46, 0x50}), &h), FrameCheck::kOk);
  EXPECT_EQ(h.theta_cdeg, 18000);
  ASSERT_EQ(DecodeHeadingFrame(Frame(0x244, {0xFF, 0xFF, 0xB9, 0xB0}), &h), FrameCheck::kOk);
  EXPECT_EQ(h.theta_cdeg, -18000);
}

TEST(SorlaFramesTest, SettingsByteFromScanRate) {
  EXPECT_EQ(SettingsByteForScanRate(20.0), 0x01);
  EXPECT_EQ(SettingsByteForScanRate(30.0), 0x02);
  EXPECT_EQ(SettingsByteForScanRate(40.0), 0x04);
  EXPECT_EQ(SettingsByteForScanRate(50.0), 0x08);
  EXPECT_EQ(SettingsByteForScanRate(19.8), 0x01);
  EXPECT_EQ(SettingsByteForScanRate(25.0), 0x00);
  EXPECT_EQ(SettingsByteForScanRate(10.0), 0x00);
}

TEST(SorlaFramesTest, ReservedIds) {
  for (uint32_t id = 0x244; id <= 0x24A; ++id) EXPECT_TRUE(IsSorlaReservedId(id)) << id;
  EXPECT_TRUE(IsSorlaReservedId(0x25F));
  EXPECT_TRUE(IsSorlaReservedId(0x260));
  EXPECT_FALSE(IsSorlaReservedId(0x243));
  EXPECT_FALSE(IsSorlaReservedId(0x24B));
  EXPECT_FALSE(IsSorlaReservedId(0x250));
  EXPECT_FALSE(IsSorlaReservedId(0x261));
}

}  // namespace
}  // namespace reflo::can
