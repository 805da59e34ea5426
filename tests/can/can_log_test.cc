#include "reflo/can/can_log.h"

#include <gtest/gtest.h>

#include <array>
#include <map>
#include <string>

#include "reflo/can/candump.h"
#include "reflo/can/cycle_encoder.h"
#include "reflo/core/pose2.h"
#include "test_util.h"

namespace reflo::can {
namespace {

using testing::CanDataPath;
using testing::Frame;
using testing::ReadFile;

class CanDataTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    StatusOr<CanLogContents> c = DecodeCanLogFile(CanDataPath(), CanLogOptions());
    ASSERT_TRUE(c.ok()) << c.status().message();
    contents_ = new CanLogContents(std::move(c).value());
  }
  static void TearDownTestSuite() { delete contents_; }
  static CanLogContents* contents_;
};
CanLogContents* CanDataTest::contents_ = nullptr;

TEST_F(CanDataTest, EveryCycleDecodes) {
  EXPECT_EQ(contents_->format, CanLogFormat::kSorlaText);
  EXPECT_EQ(contents_->lines, 4263);
  EXPECT_EQ(contents_->bad_lines, 0);
  ASSERT_EQ(contents_->cycles.size(), 1421u);
  EXPECT_EQ(contents_->decoder.incomplete_cycles, 0u);
  for (const DecodedCycle& c : contents_->cycles) {
    ASSERT_EQ(c.status.output_mode, 1);
    ASSERT_EQ(c.status.device_id, 5);
    ASSERT_EQ(c.status.settings, 1);
    ASSERT_FALSE(c.heading.has_counter);
  }
}

TEST_F(CanDataTest, StatusCounts) {
  std::map<int, int> counts;
  for (const DecodedCycle& c : contents_->cycles) ++counts[c.status.nav_status];
  EXPECT_EQ(counts, (std::map<int, int>{{1, 32}, {2, 1333}, {3, 1}, {4, 55}}));
  EXPECT_EQ(contents_->cycles[347].status.nav_status, 3);
  for (int k = 1366; k <= 1420; ++k) EXPECT_EQ(contents_->cycles[k].status.nav_status, 4) << k;
}

TEST_F(CanDataTest, HandWorkedCycles) {
  // sorla-can-protocol.md section 9: cycle, status, y mm, x mm, theta 0.01 deg.
  struct Expected {
    int cycle, status, y, x, theta;
  };
  const Expected expected[] = {{0, 2, -117, 5275, -302},     {1, 2, -136, 5396, -300},
                               {347, 3, -361, 23057, 9},     {600, 2, 62, 34657, 8531},
                               {650, 2, 883, 34298, -16221}, {1366, 4, 564, 1089, 17857}};
  for (const Expected& e : expected) {
    const DecodedCycle& c = contents_->cycles[e.cycle];
    EXPECT_EQ(c.status.nav_status, e.status) << e.cycle;
    EXPECT_EQ(c.position.y_mm, e.y) << e.cycle;
    EXPECT_EQ(c.position.x_mm, e.x) << e.cycle;
    EXPECT_EQ(c.heading.theta_cdeg, e.theta) << e.cycle;
    EXPECT_DOUBLE_EQ(c.stamp, e.cycle / 20.0);
  }
  const PoseRecord r = ToPoseRecord(contents_->cycles[0]);
  EXPECT_DOUBLE_EQ(r.T_map_vehicle.x, 5.275);
  EXPECT_DOUBLE_EQ(r.T_map_vehicle.y, -0.117);
  EXPECT_NEAR(RadToDeg(r.T_map_vehicle.theta), -3.02, 1e-12);
  EXPECT_EQ(r.status, NavStatus::kGood);
}

TEST_F(CanDataTest, MismatchBlockHoldsTheLastGoodPose) {
  const DecodedCycle& last_good = contents_->cycles[1365];
  ASSERT_TRUE(last_good.status.nav_status >= 1 && last_good.status.nav_status <= 3);
  for (int k = 1366; k <= 1420; ++k) {
    EXPECT_EQ(contents_->cycles[k].position.x_mm, 1089);
    EXPECT_EQ(contents_->cycles[k].position.y_mm, 564);
    EXPECT_EQ(contents_->cycles[k].heading.theta_cdeg, 17857);
  }
  EXPECT_EQ(last_good.position.x_mm, 1089);
  EXPECT_EQ(last_good.heading.theta_cdeg, 17857);
}

// Bytes of cycle k as the file prints them.
std::array<CanFrame, 3> FileFrames(const std::string& text, int k) {
  std::array<CanFrame, 3> out;
  size_t pos = 0;
  int line = 0;
  const uint32_t ids[] = {kSorlaStatusId, kSorlaPositionId, kSorlaHeadingId};
  while (pos < text.size() && line < 3 * k + 3) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    if (line >= 3 * k) {
      CanFrame& f = out[line - 3 * k];
      f.id = ids[line - 3 * k];
      int value = -1;
      for (size_t i = pos; i <= end; ++i) {
        const char ch = i < end ? text[i] : ' ';
        if (ch >= '0' && ch <= '9') {
          value = (value < 0 ? 0 : value * 10) + (ch - '0');
        } else if (value >= 0) {
          f.data[f.dlc++] = static_cast<uint8_t>(value);
          value = -1;
        }
      }
    }
    pos = end + 1;
    ++line;
  }
  return out;
}

LocalizationResult ResultOf(const DecodedCycle& c) {
  LocalizationResult r;
  r.stamp = c.stamp;
  r.T_map_vehicle = ToPoseRecord(c).T_map_vehicle;
  r.status = static_cast<NavStatus>(c.status.nav_status);
  return r;
}

TEST_F(CanDataTest, ReEncodingGivesTheSameBytes) {
  const std::string text = ReadFile(CanDataPath());
  CycleEncoder encoder{SorlaFrameOptions(), ExtensionFrameOptions()};
  CycleFrames frames;
  for (size_t k = 0; k < contents_->cycles.size(); ++k) {
    ASSERT_EQ(encoder.Encode(ResultOf(contents_->cycles[k]), &frames), 3);
    const std::array<CanFrame, 3> expected = FileFrames(text, static_cast<int>(k));
    for (int i = 0; i < 3; ++i) ASSERT_EQ(frames[i], expected[i]) << "cycle " << k << " frame " << i;
  }
}

TEST_F(CanDataTest, HoldPolicyReproducesSorlasMismatchBytes) {
  // With kHoldLastGood the encoder repeats the last good pose during status 4
  // whatever the localizer predicts - exactly SORLA's observed output.
  const std::string text = ReadFile(CanDataPath());
  SorlaFrameOptions options;
  options.unmatched_pose = UnmatchedPosePolicy::kHoldLastGood;
  CycleEncoder encoder{options, ExtensionFrameOptions()};
  CycleFrames frames;
  for (size_t k = 0; k < contents_->cycles.size(); ++k) {
    LocalizationResult r = ResultOf(contents_->cycles[k]);
    if (r.status == NavStatus::kMismatch) r.T_map_vehicle = Pose2(r.T_map_vehicle.x + 0.5, -3.0, 1.0);
    encoder.Encode(r, &frames);
    const std::array<CanFrame, 3> expected = FileFrames(text, static_cast<int>(k));
    for (int i = 0; i < 3; ++i) ASSERT_EQ(frames[i], expected[i]) << "cycle " << k << " frame " << i;
  }
}

TEST(SorlaTextTest, ToleratesLfMissingFinalNewlineAndTrailingSpaces) {
  const std::string text = "1 5 1 2 \n255 255 255 139 0 0 20 155 \n255 255 254 210";
  StatusOr<CanLogContents> c = DecodeCanLogText(text, "t.txt", CanLogOptions());
  ASSERT_TRUE(c.ok()) << c.status().message();
  ASSERT_EQ(c->cycles.size(), 1u);
  EXPECT_EQ(c->cycles[0].position.x_mm, 5275);
}

TEST(SorlaTextTest, EightByteHeadingVariant) {
  const std::string text =
      "1 5 1 2\r\n255 255 255 235 255 255 255 110\r\n255 255 255 96 0 0 0 57\r\n"
      "1 5 1 2\r\n255 255 255 232 255 255 255 107\r\n255 255 255 97 0 0 0 58\r\n";
  StatusOr<CanLogContents> c = DecodeCanLogText(text, "t.txt", CanLogOptions());
  ASSERT_TRUE(c.ok()) << c.status().message();
  ASSERT_EQ(c->cycles.size(), 2u);
  EXPECT_EQ(c->cycles[0].position.x_mm, -146);
  EXPECT_EQ(c->cycles[0].heading.counter, 57u);
  EXPECT_EQ(c->cycles[1].heading.theta_cdeg, -159);
  EXPECT_EQ(c->cycles[1].heading.counter, 58u);
}

TEST(SorlaTextTest, BadLinesAreCountedAndResynchronised) {
  const std::string good0 = "1 5 1 2\r\n255 255 255 139 0 0 20 155\r\n255 255 254 210\r\n";
  const std::string good1 = "1 5 1 1\r\n0 0 0 1 0 0 0 2\r\n0 0 0 3\r\n";
  // Cycle with a missing status line, a line with a bad byte, garbage, then a good one.
  const std::string text = good0 + "0 0 0 9 0 0 0 9\r\n0 0 0 9\r\n" +
                           "1 5 1 2\r\n0 0 0 1 0 0 0 256\r\n0 0 0 1\r\n" + "hello world\r\n1 5 1 2 3 4\r\n" +
                           good1;
  StatusOr<CanLogContents> c = DecodeCanLogText(text, "t.txt", CanLogOptions());
  ASSERT_TRUE(c.ok()) << c.status().message();
  ASSERT_EQ(c->cycles.size(), 2u);
  EXPECT_EQ(c->cycles[0].position.x_mm, 5275);
  EXPECT_EQ(c->cycles[1].status.nav_status, 1);
  EXPECT_EQ(c->cycles[1].heading.theta_cdeg, 3);
  EXPECT_EQ(c->bad_lines, 7);
  ASSERT_FALSE(c->first_errors.empty());
  EXPECT_EQ(c->first_errors[0].line, 4);
}

TEST(SorlaTextTest, OutOfRangeValuesDropTheCycle) {
  // Status 7 and a heading of 200.00 deg.
  const std::string text =
      "1 5 1 7\n0 0 0 1 0 0 0 2\n0 0 0 3\n1 5 1 2\n0 0 0 1 0 0 0 2\n0 0 78 32\n1 5 1 2\n0 0 0 1 0 0 0 2\n0 0 "
      "0 3\n";
  StatusOr<CanLogContents> c = DecodeCanLogText(text, "t.txt", CanLogOptions());
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->cycles.size(), 1u);
  EXPECT_EQ(c->decoder.out_of_range, 2u);
  EXPECT_EQ(c->bad_lines, 2);
}

TEST(SorlaTextTest, UnusableInputIsAnError) {
  for (const std::string& text : {std::string(""), std::string("\r\n\r\n"), std::string("garbage\n1 2 3\n"),
                                  std::string("1 5 1 2\n255 255 255 139 0 0 20 155\n"),
                                  std::string(1000, '\xff'), std::string("1 5 1 2\0\0\0", 10)}) {
    StatusOr<CanLogContents> c = DecodeCanLogText(text, "bad.txt", CanLogOptions());
    ASSERT_FALSE(c.ok());
    EXPECT_EQ(c.status().code(), StatusCode::kInvalidInput);
    EXPECT_NE(c.status().message().find("bad.txt"), std::string::npos) << c.status().message();
  }
  StatusOr<CanLogContents> missing = DecodeCanLogFile("/nonexistent/x.log", CanLogOptions());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
}

TEST(CandumpLogTest, DecodesCyclesWithExtensionsAndStamps) {
  const std::string text =
      "(1700000000.049965) can0 260#01050102\n"
      "(1700000000.049965) can0 245#FFFFFF8B0000149B\n"
      "(1700000000.049965) can0 244#FFFFFED2\n"
      "(1700000000.049965) can0 250#0029070902"
      "00\n"
      "(1700000000.099965) can0 260#01050101\n"
      "(1700000000.099965) can0 123#00\n"
      "(1700000000.099965) can0 12345678#00\n"
      "(1700000000.099965) can0 245#0000000100000002\n"
      "(1700000000.099965) can0 244#00000003\n";
  StatusOr<CanLogContents> c = DecodeCanLogText(text, "x.log", CanLogOptions());
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->format, CanLogFormat::kCandump);
  ASSERT_EQ(c->cycles.size(), 2u);
  EXPECT_DOUBLE_EQ(c->cycles[0].stamp, 1700000000.049965);
  EXPECT_EQ(c->cycles[0].position.y_mm, -117);
  ASSERT_TRUE(c->cycles[0].has_quality);
  EXPECT_NEAR(c->cycles[0].quality.rms, 0.0041, 1e-12);
  EXPECT_EQ(c->cycles[0].quality.matched, 7);
  EXPECT_FALSE(c->cycles[0].quality.has_reason);  // a DLC 6 quality frame, from before the reason byte
  const PoseRecord r = ToPoseRecord(c->cycles[0]);
  EXPECT_NEAR(r.rms, 0.0041, 1e-12);
  EXPECT_EQ(r.matched, 7);
  EXPECT_FALSE(c->cycles[1].has_quality);
  EXPECT_EQ(c->cycles[1].position.x_mm, 2);
  EXPECT_EQ(c->other_frames, 1);           // the 29-bit frame
  EXPECT_EQ(c->decoder.other_frames, 1u);  // 0x123
  EXPECT_EQ(c->bad_lines, 0);
}

TEST(CandumpLogTest, MalformedLinesAreCounted) {
  const std::string good =
      "(1.000000) can0 260#01050102\n(1.000000) can0 245#FFFFFF8B0000149B\n"
      "(1.000000) can0 244#FFFFFED2\n";
  const std::string text = good +
                           "(1.500000) can0 245#FFFFFF8B0000149B\n"  // stray: out of order
                           "(2.000000) can0 260#010501\n"            // wrong DLC
                           "(2.000000) can0 245#FFFFFF8B0000149B\n"  // cycle already broken: not counted
                           "(2.000000) can0 244#FFFFFED2\n"
                           "garbage\n(3.0 can0 260#01\n(3.000000) can0 2600#01\n(3.000000) can0 260#0G\n" +
                           good;
  StatusOr<CanLogContents> c = DecodeCanLogText(text, "x.log", CanLogOptions());
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->cycles.size(), 2u);  // the stray frame does not cost the cycle before it
  EXPECT_EQ(c->decoder.wrong_dlc, 1u);
  EXPECT_EQ(c->decoder.out_of_order, 1u);
  EXPECT_EQ(c->bad_lines, 6);
  ASSERT_GE(c->first_errors.size(), 2u);
  EXPECT_EQ(c->first_errors[0].line, 4);
  EXPECT_EQ(c->first_errors[1].line, 5);
}

}  // namespace
}  // namespace reflo::can
