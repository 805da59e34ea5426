// Native scan log (interfaces.md section 2): round trip, malformed input,
// streaming memory.
#include "reflo/io/scan_log.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

#include "test_util.h"

namespace reflo {
namespace {

using testing::IsInputError;
using testing::TempDir;
using testing::WriteText;

const std::string kHeader = "# reflo-scans 1\n";

Scan MakeScan(double stamp, int n) {
  Scan s;
  s.stamp = stamp;
  s.angle_min = -3.14159265358979;
  s.angle_increment = n > 0 ? 2.0 * 3.14159265358979 / n : 0.0;
  s.time_increment = n > 0 ? 0.05 / n : 0.0;
  for (int k = 0; k < n; ++k) {
    s.ranges.push_back(1.0 + 0.123456789 * k);
    s.intensities.push_back(100 + k);
  }
  return s;
}

Status WriteScans(const std::string& path, const std::vector<Scan>& scans) {
  auto writer = ScanWriter::Open(path);
  if (!writer.ok()) return writer.status();
  for (const Scan& s : scans) {
    Status st = (*writer)->Write(s);
    if (!st.ok()) return st;
  }
  return (*writer)->Close();
}

TEST(NativeScanLog, RoundTrip) {
  TempDir dir;
  const std::string path = dir.File("scans.txt");
  Scan a = MakeScan(1700000000.123456, 8);
  a.ranges[1] = 0.0;
  a.ranges[2] = std::numeric_limits<double>::quiet_NaN();
  a.ranges[3] = std::numeric_limits<double>::infinity();
  a.intensities[4] = 812.25;                 // non-integral intensities keep their fraction
  a.angle_increment = -0.00436332312998582;  // clockwise scanner
  Scan b = MakeScan(1700000000.173456, 0);   // a scan without beams is legal
  Scan c = MakeScan(1700000000.223456, 1440);
  const Status written = WriteScans(path, {a, b, c});
  ASSERT_TRUE(written.ok()) << written.message();

  auto reader = ScanReader::Open(path);
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  EXPECT_EQ((*reader)->format(), ScanFormat::kReflo);
  for (const Scan* want : {&a, &b, &c}) {
    Scan got;
    ASSERT_TRUE((*reader)->Next(&got).ok());
    // %.6f stamps: within half a microsecond.
    EXPECT_NEAR(got.stamp, want->stamp, 5e-7);
    // 12 significant digits: relative error below 1e-11.
    EXPECT_NEAR(got.angle_min, want->angle_min, 1e-11);
    EXPECT_NEAR(got.angle_increment, want->angle_increment, 1e-13);
    EXPECT_NEAR(got.time_increment, want->time_increment, 1e-15);
    ASSERT_EQ(got.size(), want->size());
    for (int k = 0; k < got.size(); ++k) {
      if (std::isnan(want->ranges[k])) {
        EXPECT_TRUE(std::isnan(got.ranges[k]));
      } else if (std::isinf(want->ranges[k])) {
        EXPECT_TRUE(std::isinf(got.ranges[k]));
      } else {
        // %.4f: rounding error at most 0.05 mm.
        EXPECT_NEAR(got.ranges[k], want->ranges[k], 5e-5 + 1e-12) << k;
      }
      EXPECT_EQ(got.intensities[k], want->intensities[k]) << k;
    }
  }
  Scan end;
  EXPECT_EQ((*reader)->Next(&end).code(), StatusCode::kEndOfData);
  EXPECT_EQ((*reader)->Next(&end).code(), StatusCode::kEndOfData);
}

TEST(NativeScanLog, WriterFormatsIntegersAndRanges) {
  TempDir dir;
  const std::string path = dir.File("scans.txt");
  Scan s = MakeScan(12.5, 2);
  s.ranges = {4.21349, 0.0};
  s.intensities = {812, 790};
  ASSERT_TRUE(WriteScans(path, {s}).ok());
  const std::string text = testing::ReadText(path);
  EXPECT_EQ(text.rfind(kHeader, 0), 0u);
  EXPECT_NE(text.find("12.500000 "), std::string::npos) << text;
  EXPECT_NE(text.find(" 2 4.2135 0.0000 812 790\n"), std::string::npos) << text;
}

TEST(NativeScanLog, AcceptsTabsCommentsBlankLinesAndCrlf) {
  TempDir dir;
  const std::string path =
      WriteText(dir.File("s.txt"),
                "# reflo-scans 1\r\n# a comment\r\n\r\n1.0\t0  0.1 0.01 2\t 1.5 nan\t10 20\r\n"
                "   \n2.0 0 0.1 0.01 1 inf 0\n");
  auto reader = ScanReader::Open(path);
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  Scan s;
  ASSERT_TRUE((*reader)->Next(&s).ok());
  ASSERT_EQ(s.size(), 2);
  EXPECT_EQ(s.ranges[0], 1.5);
  EXPECT_FALSE(Scan::IsReturn(s.ranges[1]));
  EXPECT_EQ(s.intensities[1], 20);
  ASSERT_TRUE((*reader)->Next(&s).ok());
  EXPECT_EQ(s.stamp, 2.0);
  EXPECT_FALSE(Scan::IsReturn(s.ranges[0]));
  EXPECT_EQ((*reader)->Next(&s).code(), StatusCode::kEndOfData);
}

struct BadLine {
  const char* name;
  const char* body;  // after the header; the bad line is line 3
};

class NativeScanLogMalformed : public ::testing::TestWithParam<BadLine> {};

TEST_P(NativeScanLogMalformed, NamesFileAndLine) {
  TempDir dir;
  const std::string path =
      WriteText(dir.File("bad.txt"), kHeader + "1.0 0 0.1 0.01 2 1.0 2.0 10 20\n" + GetParam().body + "\n");
  auto reader = ScanReader::Open(path);
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  Scan s;
  ASSERT_TRUE((*reader)->Next(&s).ok());
  const Status st = (*reader)->Next(&s);
  EXPECT_TRUE(IsInputError(st, path, 3)) << GetParam().name;
  // A failed reader stays failed.
  EXPECT_EQ((*reader)->Next(&s).code(), StatusCode::kInvalidInput);
}

INSTANTIATE_TEST_SUITE_P(Cases, NativeScanLogMalformed,
                         ::testing::Values(BadLine{"too_few_fields", "2.0 0 0.1 0.01 2 1.0 2.0 10"},
                                           BadLine{"too_many_fields", "2.0 0 0.1 0.01 2 1.0 2.0 10 20 30"},
                                           BadLine{"header_only_partly", "2.0 0 0.1"},
                                           BadLine{"non_number_range", "2.0 0 0.1 0.01 2 1.0 abc 10 20"},
                                           BadLine{"trailing_junk", "2.0 0 0.1 0.01 2 1.2x 2.0 10 20"},
                                           BadLine{"trailing_junk_stamp", "2.0s 0 0.1 0.01 2 1.0 2.0 10 20"},
                                           BadLine{"negative_count", "2.0 0 0.1 0.01 -1"},
                                           BadLine{"fractional_count", "2.0 0 0.1 0.01 1.5 1.0 10"},
                                           BadLine{"stamp_backwards", "0.5 0 0.1 0.01 2 1.0 2.0 10 20"},
                                           BadLine{"nan_stamp", "nan 0 0.1 0.01 2 1.0 2.0 10 20"},
                                           BadLine{"inf_angle", "2.0 inf 0.1 0.01 2 1.0 2.0 10 20"},
                                           BadLine{"negative_time_increment",
                                                   "2.0 0 0.1 -0.01 2 1.0 2.0 10 20"},
                                           BadLine{"negative_range", "2.0 0 0.1 0.01 2 -1.0 2.0 10 20"},
                                           BadLine{"negative_intensity", "2.0 0 0.1 0.01 2 1.0 2.0 -10 20"},
                                           BadLine{"nan_intensity", "2.0 0 0.1 0.01 2 1.0 2.0 10 nan"},
                                           BadLine{"huge_count", "2.0 0 0.1 0.01 2000000000 1.0"}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(NativeScanLog, HeaderErrors) {
  TempDir dir;
  // A wrong version is refused even under auto-detection.
  const std::string v2 = WriteText(dir.File("v2.txt"), "# reflo-scans 2\n1 0 0.1 0.01 0\n");
  EXPECT_TRUE(IsInputError(ScanReader::Open(v2).status(), v2, 1));
  // Forcing the native format on a file without the version line.
  const std::string legacy = WriteText(dir.File("legacy.txt"), "-180\t100\t50\n");
  ScanReaderOptions native;
  native.format = ScanFormat::kReflo;
  EXPECT_TRUE(IsInputError(ScanReader::Open(legacy, native).status(), legacy, 1));
  // Forcing the legacy format on a native file: its rows are not 3 numbers.
  const std::string nat = WriteText(dir.File("native.txt"), kHeader + "1.0 0 0.1 0.01 2 1.0 2.0 10 20\n");
  ScanReaderOptions sorla;
  sorla.format = ScanFormat::kSorla;
  auto r = ScanReader::Open(nat, sorla);
  EXPECT_TRUE(IsInputError(r.status(), nat, 2)) << r.status().message();
}

TEST(NativeScanLog, FileErrors) {
  TempDir dir;
  const std::string missing = dir.File("missing.txt");
  const auto m = ScanReader::Open(missing);
  EXPECT_EQ(m.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(m.status().message().rfind(missing, 0), 0u);
  EXPECT_TRUE(IsInputError(ScanReader::Open(dir.path()).status(), dir.path(), 0));
  const std::string empty = WriteText(dir.File("empty.txt"), "");
  EXPECT_TRUE(IsInputError(ScanReader::Open(empty).status(), empty, 0));
  ScanReaderOptions bad_rate;
  bad_rate.scan_rate_hz = 0.0;
  EXPECT_EQ(ScanReader::Open(empty, bad_rate).status().code(), StatusCode::kInvalidInput);
}

TEST(NativeScanLog, HeaderOnlyFileHasNoScans) {
  TempDir dir;
  const std::string path = WriteText(dir.File("s.txt"), kHeader);
  auto reader = ScanReader::Open(path);
  ASSERT_TRUE(reader.ok());
  Scan s;
  EXPECT_EQ((*reader)->Next(&s).code(), StatusCode::kEndOfData);
}

TEST(NativeScanLog, WriterRefusesInconsistentScans) {
  TempDir dir;
  const std::string path = dir.File("s.txt");
  auto writer = ScanWriter::Open(path);
  ASSERT_TRUE(writer.ok());
  Scan s = MakeScan(1.0, 3);
  s.intensities.pop_back();
  EXPECT_EQ((*writer)->Write(s).code(), StatusCode::kInvalidInput);
  Scan later = MakeScan(2.0, 3), earlier = MakeScan(1.0, 3);
  EXPECT_TRUE((*writer)->Write(later).ok());
  EXPECT_EQ((*writer)->Write(earlier).code(), StatusCode::kInvalidInput);
  writer->reset();  // never closed: nothing appears
  EXPECT_TRUE(dir.Files().empty());
}

TEST(NativeScanLog, WriterHandlesExtremeValuesWithoutCorruptingTheFile) {
  TempDir dir;
  const std::string path = dir.File("s.txt");
  auto writer = ScanWriter::Open(path);
  ASSERT_TRUE(writer.ok());
  Scan huge_stamp = MakeScan(1e300, 2);
  EXPECT_EQ((*writer)->Write(huge_stamp).code(), StatusCode::kInvalidInput);
  Scan far = MakeScan(1.0, 3);
  far.ranges = {1e300, 1e29, -0.0};  // beyond IsReturn: written as no return
  ASSERT_TRUE((*writer)->Write(far).ok());
  ASSERT_TRUE((*writer)->Close().ok());
  auto reader = ScanReader::Open(path);
  ASSERT_TRUE(reader.ok());
  Scan s;
  ASSERT_TRUE((*reader)->Next(&s).ok());
  EXPECT_FALSE(Scan::IsReturn(s.ranges[0]));
  EXPECT_NEAR(s.ranges[1], 1e29, 1e14);
  EXPECT_EQ(s.ranges[2], 0.0);
  EXPECT_EQ((*reader)->Next(&s).code(), StatusCode::kEndOfData);
}

TEST(ScanFormat, Parse) {
  EXPECT_EQ(*ParseScanFormat("auto"), ScanFormat::kAuto);
  EXPECT_EQ(*ParseScanFormat("reflo"), ScanFormat::kReflo);
  EXPECT_EQ(*ParseScanFormat("sorla"), ScanFormat::kSorla);
  EXPECT_EQ(ParseScanFormat("csv").status().code(), StatusCode::kInvalidInput);
}

// Peak resident memory of this process, kB (0 when /proc is unavailable).
long PeakRssKb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::atol(line.c_str() + 6);
  }
  return 0;
}

TEST(NativeScanLog, StreamingMemoryDoesNotGrowWithTheLog) {
  TempDir dir;
  const std::string path = dir.File("long.txt");
  constexpr int kScans = 5000, kBeams = 180;
  {
    // Written directly rather than by ScanWriter, whose fsync of the file took
    // seconds on a busy disk; the format is the same.
    std::FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs(kHeader.c_str(), f);
    for (int i = 0; i < kScans; ++i) {
      std::fprintf(f, "%.6f -3.14159265 0.0174532925 0.000138888 %d", 0.05 * i, kBeams);
      for (int k = 0; k < kBeams; ++k) std::fprintf(f, " %.4f", 1.0 + 0.0123 * k);
      for (int k = 0; k < kBeams; ++k) std::fprintf(f, " %d", 100 + k);
      std::fputc('\n', f);
    }
    std::fclose(f);
  }
  auto reader = ScanReader::Open(path);
  ASSERT_TRUE(reader.ok());
  Scan s;
  for (int i = 0; i < 100; ++i) ASSERT_TRUE((*reader)->Next(&s).ok());
  const long before_kb = PeakRssKb();
  if (before_kb == 0) GTEST_SKIP() << "no /proc/self/status";
  int n = 100;
  while ((*reader)->Next(&s).ok()) ++n;
  const long growth_kb = PeakRssKb() - before_kb;
  std::printf("peak RSS growth while streaming: %ld kB\n", growth_kb);
  EXPECT_EQ(n, kScans);
  // The file is ~10 MB and its scans would take ~14 MB as doubles; measured
  // growth while streaming the remaining 4,900 scans: 8 kB (Release), 32 kB
  // (ASan). Bound: 1 MB, below what keeping even 10% of the scans would take.
  EXPECT_LT(growth_kb, 1024) << "peak RSS grew by " << growth_kb << " kB";
}

}  // namespace
}  // namespace reflo
