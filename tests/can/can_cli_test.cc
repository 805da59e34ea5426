// `reflo can-decode` and the CAN flags of `reflo localize`, run as a user would.
#include <gtest/gtest.h>

#include "../reflo_cli.h"
#include <sys/wait.h>

#include <cstdio>
#include <string>

#include "test_util.h"

namespace reflo::can {
namespace {

using testing::CanDataPath;
using testing::ReadFile;
using testing::TempDir;

using reflo::testing::CliRun;

CliRun Reflo(const std::string& args) { return reflo::testing::RunReflo(args); }

void Write(const std::string& path, const std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  std::fwrite(text.data(), 1, text.size(), f);
  std::fclose(f);
}

TEST(CanDecodeCliTest, SorlaCaptureToPoseCsv) {
  const std::string csv = TempDir("cli") + "/sorla.csv";
  const CliRun r = Reflo("can-decode " + CanDataPath() + " --poses_out=" + csv);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("1421 cycles"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("status 0:0 1:32 2:1333 3:1 4:55 5:0"), std::string::npos) << r.output;
  const std::string text = ReadFile(csv);
  EXPECT_EQ(text.rfind("stamp,x,y,theta,status,rms,matched\n0.000000,5.275000,-0.117000,", 0), 0u)
      << text.substr(0, 200);
  size_t rows = 0;
  for (char c : text) rows += c == '\n';
  EXPECT_EQ(rows, 1422u);
}

TEST(CanDecodeCliTest, BadLinesAreReportedNotFatal) {
  const std::string dir = TempDir("cli");
  Write(dir + "/mixed.log",
        "(1.000000) can0 260#01050102\n(1.000000) can0 245#FFFFFF8B0000149B\n(1.000000) can0 244#FFFFFED2\n"
        "this is not candump\n");
  const CliRun r = Reflo("can-decode " + dir + "/mixed.log --poses_out=" + dir + "/mixed.csv");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("mixed.log:4:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1 bad lines"), std::string::npos) << r.output;
}

TEST(CanDecodeCliTest, UnusableInputIsExit2WithoutOutput) {
  const std::string dir = TempDir("cli");
  Write(dir + "/junk.txt", "nothing here\n1 2 3\n");
  const std::string csv = dir + "/never.csv";
  std::remove(csv.c_str());
  CliRun r = Reflo("can-decode " + dir + "/junk.txt --poses_out=" + csv);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("junk.txt:1:"), std::string::npos) << r.output;
  std::FILE* f = std::fopen(csv.c_str(), "r");
  EXPECT_EQ(f, nullptr);
  if (f) std::fclose(f);
  r = Reflo("can-decode " + dir + "/missing.log");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = Reflo("can-decode");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = Reflo("can-decode a b");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = Reflo("can-decode " + CanDataPath() + " --format=reflo");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = Reflo("can-decode " + CanDataPath() + " --scan_rate_hz=0");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = Reflo("can-decode " + CanDataPath() + " --format=candump");  // wrong format forced: no cycles
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

TEST(CanDecodeCliTest, JsonSummaryAndCaptureRate) {
  const std::string csv = TempDir("cli") + "/rate.csv";
  const CliRun r = Reflo("can-decode " + CanDataPath() + " --json --scan_rate_hz=10 --poses_out=" + csv);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("\"status_counts\": [0, 32, 1333, 1, 55, 0]"), std::string::npos) << r.output;
  const std::string text = ReadFile(csv);
  EXPECT_NE(text.find("\n0.100000,5.396000,-0.136000,"), std::string::npos);  // cycle 1 at 10 Hz
}

// One cycle of SORLA frames with status `status` (0x260 byte 3), then `quality` (0x250 data, hex).
std::string Cycle(const std::string& stamp, int status, const std::string& quality) {
  return "(" + stamp + ") can0 260#0105010" + std::to_string(status) + "\n(" + stamp +
         ") can0 245#FFFFFF8B0000149B\n(" + stamp + ") can0 244#FFFFFED2\n(" + stamp + ") can0 250#" +
         quality + "\n";
}

TEST(CanDecodeCliTest, QualityFrameReasonsReachThePoseCsv) {
  const std::string dir = TempDir("cli_reason");
  // Status 4 no_association (code 3), status 1 (0), status 5 with code 12 (none such: a bad frame).
  Write(dir + "/q.log", Cycle("1.000000", 4, "00290709040103") + Cycle("1.050000", 1, "00290709010000") +
                            Cycle("1.100000", 5, "0029070905010C"));
  CliRun r = Reflo("can-decode " + dir + "/q.log --poses_out=" + dir + "/q.csv");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The bad code is reported like any bad frame: its line, and counted.
  EXPECT_NE(r.output.find("q.log:12: value out of range"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1 bad lines"), std::string::npos) << r.output;
  EXPECT_EQ(ReadFile(dir + "/q.csv"),
            "stamp,x,y,theta,status,rms,matched,reason\n"
            "1.000000,5.275000,-0.117000,-0.0527089,4,0.004100,7,no_association\n"
            "1.050000,5.275000,-0.117000,-0.0527089,1,0.004100,7,\n"
            "1.100000,5.275000,-0.117000,-0.0527089,5,0.000000,0,\n");
  // DLC 6 quality frames (older logs) carry no reason: the column is left out, not filled with "none".
  Write(dir + "/old.log", Cycle("1.000000", 4, "002907090401"));
  r = Reflo("can-decode " + dir + "/old.log --json --poses_out=" + dir + "/old.csv");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("\"bad_lines\": 0,"), std::string::npos) << r.output;
  EXPECT_EQ(ReadFile(dir + "/old.csv"),
            "stamp,x,y,theta,status,rms,matched\n1.000000,5.275000,-0.117000,-0.0527089,4,0.004100,7\n");
}

TEST(LocalizeCanCliTest, MissingInterfaceIsExit2WithoutOutput) {
  const std::string dir = TempDir("cli_localize");
  CliRun r = Reflo("simulate --scenario=corridor_1.4 --max_scans=3 --out_dir=" + dir + "/sim");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string csv = dir + "/poses.csv", log = dir + "/can.log";
  std::remove(csv.c_str());
  std::remove(log.c_str());
  const std::string inputs =
      "localize --map=" + dir + "/sim/map.yaml --scans=" + dir + "/sim/scans.log --poses_out=" + csv;
  r = Reflo(inputs + " --can_log=" + log + " --can_iface=nosuchcan7");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("nosuchcan7"), std::string::npos) << r.output;
  EXPECT_EQ(ReadFile(csv), "");
  EXPECT_EQ(ReadFile(log), "");
  // And with a log only, the log holds three frames per scan.
  r = Reflo(inputs + " --can_log=" + log);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("can: 3 cycles, 9 frames"), std::string::npos) << r.output;
  const std::string text = ReadFile(log);
  size_t lines = 0;
  for (char c : text) lines += c == '\n';
  EXPECT_EQ(lines, 9u);
  EXPECT_EQ(text.find(") can0 260#0105010"), 18u) << text;
}


// The frame options come from the config file's can sections.
TEST(LocalizeCanCliTest, ConfigSetsDeviceIdHeadingFormatAndExtensions) {
  const std::string dir = TempDir("cli_can_config");
  CliRun r = Reflo("simulate --scenario=corridor_1.4 --max_scans=3 --out_dir=" + dir + "/sim");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string config = dir + "/site.yaml", log = dir + "/can.log";
  // can_input is for `run`; a replay ignores it rather than failing on the shared file.
  Write(config,
        "can: {device_id: 9, heading_format: eight_bytes}\n"
        "can_extensions: {quality: true, quality_id: 0x300}\n"
        "can_input: {enabled: true}\n");
  r = Reflo("localize --map=" + dir + "/sim/map.yaml --scans=" + dir + "/sim/scans.log --poses_out=" + dir +
            "/poses.csv --can_log=" + log + " --config=" + config);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("can: 3 cycles, 12 frames"), std::string::npos) << r.output;
  const std::string text = ReadFile(log);
  size_t status_frames = 0, heading8 = 0, quality = 0;
  for (size_t at = 0; (at = text.find(" can0 ", at)) != std::string::npos; ++at) {
    const std::string frame = text.substr(at + 6, text.find('\n', at) - at - 6);
    if (frame.rfind("260#0109", 0) == 0) ++status_frames;              // device ID 9 in byte 1
    if (frame.rfind("244#", 0) == 0 && frame.size() == 4 + 16) ++heading8;  // 8 data bytes
    if (frame.rfind("300#", 0) == 0) ++quality;
  }
  EXPECT_EQ(status_frames, 3u) << text;
  EXPECT_EQ(heading8, 3u) << text;
  EXPECT_EQ(quality, 3u) << text;
  // A bad key is exit 2 naming the file and line, with no output written.
  Write(config, "can:\n  device_id: 9\n  heading: eight_bytes\n");
  std::remove(log.c_str());
  r = Reflo("localize --map=" + dir + "/sim/map.yaml --scans=" + dir + "/sim/scans.log --poses_out=" + dir +
            "/poses2.csv --can_log=" + log + " --config=" + config);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("site.yaml:3: unknown key 'can.heading'"), std::string::npos) << r.output;
  EXPECT_EQ(ReadFile(log), "");
}

// Input frames are read from SocketCAN only: `run` refuses them without --can
// before it touches the scanner.
TEST(RunCanCliTest, InputFramesWithoutCanInterfaceIsExit2) {
  const std::string dir = TempDir("cli_run_input");
  CliRun r = Reflo("simulate --scenario=corridor_1.4 --max_scans=1 --out_dir=" + dir + "/sim");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  Write(dir + "/input.yaml", "can_input: {enabled: true}\n");
  r = Reflo("run --scanner=127.0.0.1:1 --map=" + dir + "/sim/map.yaml --config=" + dir + "/input.yaml");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("can_input.enabled needs --can=IFACE"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace reflo::can
