// Legacy SORLA scan logs (interfaces.md section 3, sorla-files.md section 5).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "reflo/core/pose2.h"
#include "reflo/io/scan_log.h"
#include "test_util.h"

namespace reflo {
namespace {

using testing::IsInputError;
using testing::TempDir;
using testing::WriteText;

// One revolution of `beams` rows from -180 deg, written as degrees or as
// radians with 6 significant digits (as the GUI does). Distance encodes the
// revolution and beam so that the split can be checked.
std::string Revolution(int rev, int beams, bool radians, const char* eol = "\n", int skip_beam = -1) {
  std::string out;
  char line[96];
  for (int k = 0; k < beams; ++k) {
    if (k == skip_beam) continue;
    const double deg = -180.0 + 360.0 * k / beams;
    const int distance = k == 3 ? 0 : 1000 * (rev + 1) + k;
    if (radians) {
      std::snprintf(line, sizeof(line), "%.6g\t%d\t%d%s", DegToRad(deg) - (k == 0 ? 4e-6 : 0.0), distance,
                    300 + k, eol);
    } else {
      std::snprintf(line, sizeof(line), "%.6g\t%d\t%d%s", deg, distance, 300 + k, eol);
    }
    out += line;
  }
  return out;
}

std::vector<Scan> ReadAll(const std::string& path, const ScanReaderOptions& options, Status* end) {
  std::vector<Scan> scans;
  auto reader = ScanReader::Open(path, options);
  if (!reader.ok()) {
    *end = reader.status();
    return scans;
  }
  EXPECT_EQ((*reader)->format(), ScanFormat::kSorla);
  Scan s;
  while ((*end = (*reader)->Next(&s)).ok()) scans.push_back(s);
  return scans;
}

constexpr char kVariantA[] =
    "#File type: data_capture\n#Scan frequency(Hz): 20\n#SamplePerScan(Point): 1440\n#Data round: NA\n"
    "#Last time changed: 2019-01-01\n";
constexpr char kVariantB[] = "#RPLIDAR SCAN DATA\n#COUNT=165\n#Angule\tDistance\tQuality\n";

TEST(SorlaScanLog, VariantAFiveHeaderLinesRadians) {
  TempDir dir;
  const std::string path =
      WriteText(dir.File("a.txt"), kVariantA + Revolution(0, 1440, true) + Revolution(1, 1440, true) +
                                       Revolution(2, 1440, true));
  ScanReaderOptions options;
  options.legacy_start_stamp = 100.0;
  Status end;
  const auto scans = ReadAll(path, options, &end);
  EXPECT_EQ(end.code(), StatusCode::kEndOfData) << end.message();
  ASSERT_EQ(scans.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const Scan& s = scans[i];
    ASSERT_EQ(s.size(), 1440);
    EXPECT_DOUBLE_EQ(s.stamp, 100.0 + 0.05 * i);
    EXPECT_DOUBLE_EQ(s.time_increment, 0.05 / 1440);
    // First row -3.1416 (6 digits); the step comes from the rows themselves.
    EXPECT_NEAR(s.angle_min, -3.14160, 1e-5);
    EXPECT_NEAR(s.angle_increment, DegToRad(0.25), 2e-8);
    EXPECT_DOUBLE_EQ(s.ranges[5], (1000.0 * (i + 1) + 5) * 1e-3);
    EXPECT_EQ(s.ranges[3], 0.0);  // 0 mm: no return
    EXPECT_EQ(s.intensities[7], 307);
  }
}

TEST(SorlaScanLog, VariantBThreeHeaderLinesDegrees) {
  TempDir dir;
  const std::string path =
      WriteText(dir.File("b.txt"), kVariantB + Revolution(0, 1680, false) + Revolution(1, 1680, false));
  Status end;
  const auto scans = ReadAll(path, {}, &end);
  EXPECT_EQ(end.code(), StatusCode::kEndOfData) << end.message();
  ASSERT_EQ(scans.size(), 2u);
  EXPECT_EQ(scans[0].size(), 1680);
  EXPECT_NEAR(scans[0].angle_min, -kPi, 1e-12);
  // Degrees printed with 6 digits: mean step within 1e-8 rad of 360/1680 deg.
  EXPECT_NEAR(scans[1].angle_increment, DegToRad(360.0 / 1680), 1e-8);
  EXPECT_DOUBLE_EQ(scans[1].stamp, 0.05);
}

TEST(SorlaScanLog, VariantCNoHeaderCrlfAndCountedRevolutions) {
  TempDir dir;
  // Revolution 1 lost a beam: counts are counted per revolution, not assumed.
  const std::string path = WriteText(dir.File("c.txt"), Revolution(0, 1440, false, "\r\n") +
                                                            Revolution(1, 1440, false, "\r\n", 100) +
                                                            Revolution(2, 1440, false, "\r\n"));
  ScanReaderOptions options;
  options.scan_rate_hz = 10.0;
  Status end;
  const auto scans = ReadAll(path, options, &end);
  EXPECT_EQ(end.code(), StatusCode::kEndOfData) << end.message();
  ASSERT_EQ(scans.size(), 3u);
  EXPECT_EQ(scans[0].size(), 1440);
  EXPECT_EQ(scans[1].size(), 1439);
  EXPECT_EQ(scans[2].size(), 1440);
  EXPECT_DOUBLE_EQ(scans[2].stamp, 0.2);
  EXPECT_DOUBLE_EQ(scans[1].time_increment, 0.1 / 1439);
  // The no-header variant keeps its first three samples.
  EXPECT_DOUBLE_EQ(scans[0].ranges[0], 1.0);
}

TEST(SorlaScanLog, RadianStartWrittenAsMinus314159CountsAsRevolutionStart) {
  TempDir dir;
  std::string text = "#h\n";
  for (int rev = 0; rev < 2; ++rev) {
    text += "-3.14159\t1000\t100\n";  // -179.9998 deg
    for (int k = 1; k < 720; ++k) {
      char line[64];
      std::snprintf(line, sizeof(line), "%.6g\t%d\t100\n", -kPi + k * 2 * kPi / 720, 1000 + k);
      text += line;
    }
  }
  const std::string path = WriteText(dir.File("r.txt"), text);
  Status end;
  const auto scans = ReadAll(path, {}, &end);
  ASSERT_EQ(scans.size(), 2u) << end.message();
  EXPECT_EQ(scans[0].size(), 720);
  EXPECT_EQ(scans[1].size(), 720);
}

TEST(SorlaScanLog, RevolutionWhoseMinus180BeamWasLostStillSplits) {
  TempDir dir;
  const std::string path =
      WriteText(dir.File("lost.txt"), Revolution(0, 1440, false) + Revolution(1, 1440, false, "\n", 0) +
                                          Revolution(2, 1440, false));
  Status end;
  const auto scans = ReadAll(path, {}, &end);
  ASSERT_EQ(scans.size(), 3u) << end.message();
  EXPECT_EQ(scans[1].size(), 1439);
  EXPECT_NEAR(scans[1].angle_min, DegToRad(-179.75), 1e-12);
}

TEST(SorlaScanLog, AnglesThatNeverWrapAreRefused) {
  TempDir dir;
  std::string text;
  char line[64];
  for (int k = 0; k < 100001; ++k) {
    std::snprintf(line, sizeof(line), "%d\t1000\t100\n", -179 + k);  // unwrapped, ever growing
    text += line;
  }
  const std::string path = WriteText(dir.File("spin.txt"), text);
  Status end;
  const auto scans = ReadAll(path, {}, &end);
  EXPECT_TRUE(scans.empty());
  EXPECT_TRUE(IsInputError(end, path, 100001)) << end.message();
}

TEST(SorlaScanLog, ZeroTo360DegreeLogsSplitAtTheWrap) {
  TempDir dir;
  std::string text;
  char line[64];
  for (int rev = 0; rev < 2; ++rev) {
    for (int k = 0; k < 1440; ++k) {
      std::snprintf(line, sizeof(line), "%g\t1000\t100\n", 0.25 * k);
      text += line;
    }
  }
  const std::string path = WriteText(dir.File("z.txt"), text);
  Status end;
  const auto scans = ReadAll(path, {}, &end);
  ASSERT_EQ(scans.size(), 2u) << end.message();
  EXPECT_EQ(scans[1].size(), 1440);
}

TEST(SorlaScanLog, PartialFirstRevolution) {
  TempDir dir;
  // The capture began at +90 deg: rows until the wrap form the first scan.
  std::string text;
  for (int k = 0; k < 360; ++k) {
    char line[64];
    std::snprintf(line, sizeof(line), "%g\t%d\t100\n", 90.0 + 0.25 * k, 500);
    text += line;
  }
  text += Revolution(0, 1440, false);
  const std::string path = WriteText(dir.File("p.txt"), text);
  Status end;
  const auto scans = ReadAll(path, {}, &end);
  ASSERT_EQ(scans.size(), 2u) << end.message();
  EXPECT_EQ(scans[0].size(), 360);
  EXPECT_NEAR(scans[0].angle_min, DegToRad(90.0), 1e-12);
  EXPECT_EQ(scans[1].size(), 1440);
}

TEST(SorlaScanLog, AnyWhitespaceAndNanDistanceIsNoReturn) {
  TempDir dir;
  const std::string path =
      WriteText(dir.File("w.txt"), "-180   763 399\n  -179.75\t785  392  \n-179.5 nan 10\n");
  Status end;
  const auto scans = ReadAll(path, {}, &end);
  ASSERT_EQ(scans.size(), 1u) << end.message();
  ASSERT_EQ(scans[0].size(), 3);
  EXPECT_DOUBLE_EQ(scans[0].ranges[1], 0.785);
  EXPECT_FALSE(Scan::IsReturn(scans[0].ranges[2]));
}

struct BadRow {
  const char* name;
  const char* row;
};

class SorlaScanLogMalformed : public ::testing::TestWithParam<BadRow> {};

TEST_P(SorlaScanLogMalformed, NamesFileAndLine) {
  TempDir dir;
  // Three header lines, then a good row (line 4), then the bad row (line 5).
  const std::string path =
      WriteText(dir.File("bad.txt"), std::string(kVariantB) + "-180\t763\t399\n" + GetParam().row + "\n");
  Status end;
  const auto scans = ReadAll(path, {}, &end);
  EXPECT_TRUE(IsInputError(end, path, 5)) << GetParam().name;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, SorlaScanLogMalformed,
    ::testing::Values(BadRow{"four_fields", "-179.75\t785\t392\t1"}, BadRow{"two_fields", "-179.75\t785"},
                      BadRow{"text", "-179.75\tfar\t392"}, BadRow{"trailing_junk", "-179.75\t785\t1.2x"},
                      BadRow{"nan_angle", "nan\t785\t392"}, BadRow{"negative_distance", "-179.75\t-785\t392"},
                      BadRow{"negative_intensity", "-179.75\t785\t-392"},
                      BadRow{"inf_intensity", "-179.75\t785\tinf"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(SorlaScanLog, BadRowAfterGoodRevolutionsInTheLookAhead) {
  TempDir dir;
  // Radian logs are read ahead to decide the unit; a bad row inside the
  // look-ahead is reported only after the revolutions before it.
  std::string text = kVariantA + Revolution(0, 1440, true);
  text += "-3.1416\t1000\t1\n";  // revolution 1 begins, ending revolution 0
  const long bad_line = 5 + 1440 + 2;
  text += "-3.13722\toops\t1\n";
  const std::string path = WriteText(dir.File("bad.txt"), text);
  auto reader = ScanReader::Open(path);
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  Scan s;
  ASSERT_TRUE((*reader)->Next(&s).ok());
  EXPECT_EQ(s.size(), 1440);
  EXPECT_TRUE(IsInputError((*reader)->Next(&s), path, bad_line));
}

TEST(SorlaScanLog, NotAScanLog) {
  TempDir dir;
  // A SORLA reflector map is three numbers per row too: its file type gives it away.
  const std::string map =
      WriteText(dir.File("map.txt"), "#File type: reflector_map\n#Reflector map ID: 001\n1\t1338\t-1666\n");
  Status end;
  ReadAll(map, {}, &end);
  EXPECT_TRUE(IsInputError(end, map, 1)) << end.message();
  // A file of text only.
  const std::string text = WriteText(dir.File("text.txt"), "#a\nfoo bar\nbaz\n");
  ReadAll(text, {}, &end);
  EXPECT_TRUE(IsInputError(end, text, 0)) << end.message();
  // Many lines of text are not a header.
  const std::string prose = WriteText(dir.File("prose.txt"), "a\nb\nc\nd\ne\nf\ng\n-180 1 1\n");
  ReadAll(prose, {}, &end);
  EXPECT_TRUE(IsInputError(end, prose, 6)) << end.message();
  // A pose CSV handed over as a scan log.
  const std::string csv =
      WriteText(dir.File("p.csv"), "stamp,x,y,theta,status,rms,matched\n1.0,1,2,3,1,0,3\n");
  ReadAll(csv, {}, &end);
  EXPECT_EQ(end.code(), StatusCode::kInvalidInput) << end.message();
}

long PeakRssKb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::atol(line.c_str() + 6);
  }
  return 0;
}

TEST(SorlaScanLog, StreamingMemoryDoesNotGrowWithTheLog) {
  TempDir dir;
  const std::string path = dir.File("long.txt");
  constexpr int kRevs = 1000, kBeams = 720;
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs(kVariantA, f);
    for (int i = 0; i < kRevs; ++i) std::fputs(Revolution(i, kBeams, true).c_str(), f);
    std::fclose(f);
  }
  auto reader = ScanReader::Open(path);
  ASSERT_TRUE(reader.ok());
  Scan s;
  for (int i = 0; i < 50; ++i) ASSERT_TRUE((*reader)->Next(&s).ok());
  const long before_kb = PeakRssKb();
  if (before_kb == 0) GTEST_SKIP() << "no /proc/self/status";
  int n = 50;
  while ((*reader)->Next(&s).ok()) ++n;
  const long growth_kb = PeakRssKb() - before_kb;
  std::printf("peak RSS growth while streaming: %ld kB\n", growth_kb);
  EXPECT_EQ(n, kRevs);
  // 720,000 rows (~13 MB of text, ~11 MB as scans); measured growth for the
  // last 950 revolutions: 0 kB (Release), 32 kB (ASan). Bound: 1 MB.
  EXPECT_LT(growth_kb, 1024) << "peak RSS grew by " << growth_kb << " kB";
}

}  // namespace
}  // namespace reflo
