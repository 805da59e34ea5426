#include "reflo/can/candump.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <string>

#include "test_util.h"

namespace reflo::can {
namespace {

using testing::Frame;
using testing::ReadFile;
using testing::TempDir;

std::string Line(const CanFrame& f, double stamp, const char* iface = "can0") {
  char buf[kCandumpLineMax];
  const size_t n = FormatCandumpLine(f, stamp, iface, buf, sizeof(buf));
  return std::string(buf, n);
}

TEST(CandumpFormatTest, InterfaceSpecExample) {
  EXPECT_EQ(Line(Frame(0x245, {0xFF, 0xFF, 0xFF, 0x8B, 0, 0, 0x14, 0x9B}), 1700000000.049965),
            "(1700000000.049965) can0 245#FFFFFF8B0000149B\n");
  EXPECT_EQ(Line(Frame(0x260, {1, 5, 1, 2}), 1700000000.049965), "(1700000000.049965) can0 260#01050102\n");
}

TEST(CandumpFormatTest, StampPaddingRoundingAndEdgeCases) {
  EXPECT_EQ(Line(Frame(0x7, {}), 0.05), "(0000000000.050000) can0 007#\n");
  EXPECT_EQ(Line(Frame(0x7FF, {0xAB}), 12.9999996, "vcan0"), "(0000000013.000000) vcan0 7FF#AB\n");
  EXPECT_EQ(Line(Frame(0x1, {0}), -3.0), "(0000000000.000000) can0 001#00\n");
  EXPECT_EQ(Line(Frame(0x1, {0}), std::nan("")), "(0000000000.000000) can0 001#00\n");
  char tiny[8];
  EXPECT_EQ(FormatCandumpLine(Frame(0x1, {0}), 1.0, "can0", tiny, sizeof(tiny)), 0u);
}

TEST(CandumpParseTest, RoundTrip) {
  const CanFrame f = Frame(0x244, {0xFF, 0xFF, 0xFE, 0xD2});
  CanFrame back;
  double stamp = 0;
  std::string error;
  ASSERT_EQ(ParseCandumpLine(Line(f, 1700000000.050230), &back, &stamp, &error), CandumpLine::kFrame)
      << error;
  EXPECT_EQ(back, f);
  EXPECT_DOUBLE_EQ(stamp, 1700000000.050230);
  ASSERT_EQ(ParseCandumpLine("(1.5) can1 1ab#ff00 R", &back, &stamp, &error), CandumpLine::kFrame) << error;
  EXPECT_EQ(back, Frame(0x1AB, {0xFF, 0x00}));
}

TEST(CandumpParseTest, OtherFramesAreNotErrors) {
  CanFrame f;
  double t;
  std::string e;
  EXPECT_EQ(ParseCandumpLine("(1.0) can0 12345678#00", &f, &t, &e), CandumpLine::kOther);  // 29-bit
  EXPECT_EQ(ParseCandumpLine("(1.0) can0 123#R", &f, &t, &e), CandumpLine::kOther);        // RTR
  EXPECT_EQ(ParseCandumpLine("(1.0) can0 123##1AABB", &f, &t, &e), CandumpLine::kOther);   // CAN FD
  EXPECT_EQ(ParseCandumpLine("(1.0) can0 123#1122334455667788_E", &f, &t, &e), CandumpLine::kOther);
  EXPECT_EQ(ParseCandumpLine("   ", &f, &t, &e), CandumpLine::kBlank);
}

TEST(CandumpParseTest, MalformedLines) {
  const char* bad[] = {
      "garbage",
      "(1.0)",
      "(1.0) can0",
      "(abc) can0 123#00",
      "(1.0.0) can0 123#00",
      "(.5) can0 123#00",
      "1.0 can0 123#00",
      "(1.0) can0 12300",
      "(1.0) can0 800#00",   // above 11 bits
      "(1.0) can0 1234#00",  // 4 digits
      "(1.0) can0 #00",
      "(1.0) can0 123#0",                   // odd digits
      "(1.0) can0 123#001122334455667788",  // 9 bytes
      "(1.0) can0 123#zz",
      "(1.0) can0 123#00 extra",
      "(1.0) can0 123#00 R T",
      "(1e5) can0 123#00",
      "(99999999999999999999999999999999999999999999999999.0) can0 123#00",
  };
  for (const char* line : bad) {
    CanFrame f;
    double t;
    std::string e;
    EXPECT_EQ(ParseCandumpLine(line, &f, &t, &e), CandumpLine::kBad) << line;
    EXPECT_FALSE(e.empty()) << line;
  }
}

TEST(CandumpSinkTest, WritesAtomicallyOnClose) {
  const std::string path = TempDir("candump") + "/out.log";
  std::remove(path.c_str());
  CandumpSinkOptions o;
  o.path = path;
  o.flush_every_frames = 2;
  StatusOr<std::unique_ptr<CandumpSink>> sink = CandumpSink::Open(o);
  ASSERT_TRUE(sink.ok()) << sink.status().message();
  EXPECT_EQ((*sink)->Send(Frame(0x260, {1, 5, 1, 2}), 1.25), SendResult::kSent);
  EXPECT_EQ((*sink)->Send(Frame(0x245, {0, 0, 0, 1, 0, 0, 0, 2}), 1.25), SendResult::kSent);
  EXPECT_EQ((*sink)->Send(Frame(0x244, {0, 0, 0, 3}), 1.25), SendResult::kSent);
  struct stat st;
  EXPECT_NE(stat(path.c_str(), &st), 0) << "the log must not appear before Close()";
  ASSERT_TRUE((*sink)->Close().ok());
  EXPECT_EQ(ReadFile(path),
            "(0000000001.250000) can0 260#01050102\n"
            "(0000000001.250000) can0 245#0000000100000002\n"
            "(0000000001.250000) can0 244#00000003\n");
  EXPECT_EQ((*sink)->counters().sent, 3u);
  EXPECT_TRUE((*sink)->Close().ok());  // idempotent
  EXPECT_EQ((*sink)->Send(Frame(0x260, {1, 5, 1, 2}), 2.0), SendResult::kDroppedError);
}

TEST(CandumpSinkTest, DestroyedWithoutCloseLeavesNoFile) {
  const std::string path = TempDir("candump") + "/abandoned.log";
  std::remove(path.c_str());
  {
    CandumpSinkOptions o;
    o.path = path;
    StatusOr<std::unique_ptr<CandumpSink>> sink = CandumpSink::Open(o);
    ASSERT_TRUE(sink.ok());
    (*sink)->Send(Frame(0x260, {1, 5, 1, 2}), 1.0);
  }
  struct stat st;
  EXPECT_NE(stat(path.c_str(), &st), 0);
}

TEST(CandumpSinkTest, BadOptionsAndPaths) {
  CandumpSinkOptions o;
  EXPECT_FALSE(CandumpSink::Open(o).ok());  // no path
  o.path = "/nonexistent-dir/x.log";
  EXPECT_FALSE(CandumpSink::Open(o).ok());
  o.path = TempDir("candump") + "/x.log";
  o.iface_name = "can 0";
  EXPECT_EQ(CandumpSink::Open(o).status().code(), StatusCode::kInvalidInput);
  o.iface_name = "can0";
  o.flush_every_frames = 0;
  EXPECT_EQ(CandumpSink::Open(o).status().code(), StatusCode::kInvalidInput);
}

TEST(CandumpSinkTest, WriteFailureIsCountedAndReported) {
  // A child process with a 1 kB file-size limit stands in for a full disk:
  // writes beyond it fail with EFBIG. The log must not appear.
  const std::string path = TempDir("candump") + "/full.log";
  std::remove(path.c_str());
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    signal(SIGXFSZ, SIG_IGN);
    struct rlimit limit = {1000, 1000};
    setrlimit(RLIMIT_FSIZE, &limit);
    CandumpSinkOptions o;
    o.path = path;
    o.flush_every_frames = 1;
    StatusOr<std::unique_ptr<CandumpSink>> sink = CandumpSink::Open(o);
    if (!sink.ok()) _exit(3);
    for (int i = 0; i < 100; ++i) (*sink)->Send(Frame(0x260, {1, 5, 1, 2}), 1.0);
    const bool dropped = (*sink)->counters().dropped_error > 0 || (*sink)->counters().sent == 100;
    const Status closed = (*sink)->Close();
    _exit(!closed.ok() && dropped ? 0 : 4);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  struct stat st;
  EXPECT_NE(stat(path.c_str(), &st), 0) << "a failed log must not appear under its name";
}

}  // namespace
}  // namespace reflo::can
