// `reflo evaluate` run as a user would: the real binary, real files.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <string>
#include <utility>

#include "../io/test_util.h"
#include "reflo/io/map_io.h"
#include "reflo/io/mount_io.h"
#include "reflo/io/pose_csv.h"

namespace reflo {
namespace {

using testing::TempDir;
using testing::WriteText;

struct CliRun {
  int exit_code = -1;
  std::string out;
  std::string err;
};

CliRun Evaluate(const TempDir& dir, const std::string& args) {
  const std::string err_path = dir.File("stderr.txt");
  const std::string cmd = std::string(REFLO_BINARY) + " evaluate " + args + " 2>" + err_path;
  CliRun run;
  std::FILE* pipe = ::popen(cmd.c_str(), "r");
  if (pipe == nullptr) return run;
  char buffer[4096];
  size_t n;
  while ((n = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0) run.out.append(buffer, n);
  const int status = ::pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.err = testing::ReadText(err_path);
  std::remove(err_path.c_str());
  return run;
}

std::string WritePoses(const TempDir& dir, const std::string& name, double x_offset) {
  const std::string path = dir.File(name);
  auto writer = PoseCsvWriter::Open(path);
  EXPECT_TRUE(writer.ok());
  for (int i = 0; i < 40; ++i) {
    PoseRecord r;
    r.stamp = 1700000000.049965 + 0.05 * i;
    r.T_map_vehicle = Pose2(1.0 + 0.07 * i + x_offset, -0.5 + 0.01 * i, 0.02 * i);
    r.status = NavStatus::kExcellent;
    r.matched = 5;
    EXPECT_TRUE((*writer)->Write(r).ok());
  }
  EXPECT_TRUE((*writer)->Close().ok());
  return path;
}

TEST(EvaluateCli, PerfectPoseFileGivesZeroError) {
  TempDir dir;
  const std::string truth = WritePoses(dir, "truth.csv", 0.0);
  const std::string poses = WritePoses(dir, "poses.csv", 0.0);
  const CliRun json = Evaluate(dir, "--json --poses=" + poses + " --truth=" + truth);
  ASSERT_EQ(json.exit_code, 0) << json.err;
  EXPECT_NE(json.out.find("\"scans\": 40"), std::string::npos) << json.out;
  EXPECT_NE(json.out.find("\"mean_mm\": 0.0000,"), std::string::npos) << json.out;
  EXPECT_NE(json.out.find("\"rms_mm\": 0.0000,"), std::string::npos) << json.out;
  EXPECT_NE(json.out.find("\"max_mm\": 0.0000,"), std::string::npos) << json.out;
  EXPECT_NE(json.out.find("\"heading_max_deg\": 0.00000,"), std::string::npos) << json.out;
  EXPECT_NE(json.out.find("\"localized_share\": 1.000000,"), std::string::npos) << json.out;
  EXPECT_NE(json.out.find("\"false_confidence\": 0,"), std::string::npos) << json.out;
  EXPECT_EQ(json.out.find('\n'), json.out.size() - 1) << "one JSON line";
  EXPECT_TRUE(json.err.empty()) << json.err;

  const CliRun table = Evaluate(dir, "--poses=" + poses + " --truth=" + truth);
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("position error (mm)"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("100.00 %"), std::string::npos) << table.out;
}

// Pose CSVs now end with `reason` (interfaces.md section 9); truth files, older
// outputs and the simulator's truth.csv do not. evaluate reads every pairing.
TEST(EvaluateCli, ReadsPoseFilesWithAndWithoutTheReasonColumn) {
  TempDir dir;
  const std::string truth = dir.File("truth.csv");
  const std::string poses = dir.File("poses.csv");
  auto t = PoseCsvWriter::Open(truth, {}, PoseCsvWriter::ReasonColumn::kOmit);
  auto p = PoseCsvWriter::Open(poses);
  ASSERT_TRUE(t.ok() && p.ok());
  for (int i = 0; i < 40; ++i) {
    PoseRecord r;
    r.stamp = 1700000000.049965 + 0.05 * i;
    r.T_map_vehicle = Pose2(1.0 + 0.07 * i, -0.5, 0.0);
    r.status = NavStatus::kExcellent;
    ASSERT_TRUE((*t)->Write(r).ok());
    if (i % 4 == 0) {  // 10 of 40 not localized, each with its reason
      r.status = NavStatus::kMismatch;
      r.reason = FailReason::kJump;
    }
    ASSERT_TRUE((*p)->Write(r).ok());
  }
  ASSERT_TRUE((*t)->Close().ok() && (*p)->Close().ok());
  ASSERT_EQ(testing::ReadText(truth).rfind("stamp,x,y,theta,status,rms,matched\n", 0), 0u);
  ASSERT_EQ(testing::ReadText(poses).rfind("stamp,x,y,theta,status,rms,matched,reason\n", 0), 0u);
  for (const auto& [a, b] : {std::pair{poses, truth}, std::pair{truth, poses}, std::pair{poses, poses}}) {
    const CliRun run = Evaluate(dir, "--json --poses=" + a + " --truth=" + b);
    ASSERT_EQ(run.exit_code, 0) << run.err;
    EXPECT_NE(run.out.find("\"scans\": 40"), std::string::npos) << run.out;
  }
  const CliRun run = Evaluate(dir, "--json --poses=" + poses + " --truth=" + truth);
  EXPECT_NE(run.out.find("\"localized_share\": 0.750000,"), std::string::npos) << run.out;
}

TEST(EvaluateCli, OffsetPosesAndMapAndMountComparison) {
  TempDir dir;
  const std::string truth = WritePoses(dir, "truth.csv", 0.0);
  const std::string poses = WritePoses(dir, "poses.csv", 0.012);
  ReflectorMap map;
  map.reflectors = {{1, {0, 0}, 0.04, false}, {2, {10, 0}, 0.04, false}, {3, {0, 10}, 0.04, false}};
  ASSERT_TRUE(WriteMap(dir.File("true_map.yaml"), map).ok());
  map.reflectors[1].position.x() += 0.003;
  ASSERT_TRUE(WriteMap(dir.File("map.yaml"), map).ok());
  Mount mount, true_mount;
  true_mount.T_vehicle_lidar = Pose2(0.5, 0, 0);
  mount.T_vehicle_lidar = Pose2(0.502, 0, 0);
  ASSERT_TRUE(WriteMount(dir.File("mount.yaml"), mount).ok());
  ASSERT_TRUE(WriteMount(dir.File("true_mount.yaml"), true_mount).ok());
  const CliRun run =
      Evaluate(dir, "--json --poses=" + poses + " --truth=" + truth + " --map=" + dir.File("map.yaml") +
                        " --true_map=" + dir.File("true_map.yaml") + " --mount=" + dir.File("mount.yaml") +
                        " --true_mount=" + dir.File("true_mount.yaml"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("\"mean_mm\": 12.0000,"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("\"map_max_mm\": 3.0000,"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("\"map_worst_id\": 2,"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("\"mount_x_error_mm\": 2.0000,"), std::string::npos) << run.out;
}

TEST(EvaluateCli, BadInputIsExitTwoWithOneLine) {
  TempDir dir;
  const std::string truth = WritePoses(dir, "truth.csv", 0.0);
  const std::string bad =
      WriteText(dir.File("bad.csv"), "stamp,x,y,theta,status,rms,matched\n1.0,1,2,0.5,7,0,3\n");
  struct Case {
    std::string args;
    std::string must_mention;
  };
  const Case cases[] = {
      {"--truth=" + truth, "--poses"},
      {"--poses=" + truth, "--truth"},
      {"--poses=" + bad + " --truth=" + truth, bad + ":2:"},
      {"--poses=" + dir.File("missing.csv") + " --truth=" + truth, "missing.csv"},
      {"--poses=" + truth + " --truth=" + dir.path(), dir.path()},
      {"--poses=" + truth + " --truth=" + truth + " --map=" + dir.File("m.yaml"), "--true_map"},
      {"--poses=" + truth + " --truth=" + truth + " --true_mount=" + dir.File("m.yaml"), "--mount"},
      {"--poses=" + truth + " --truth=" + truth + " --stamp_tolerance_s=-1", "stamp_tolerance"},
      {"--poses=" + truth + " --truth=" + truth + " --no_such_flag=1", "no_such_flag"},
  };
  for (const Case& c : cases) {
    const CliRun run = Evaluate(dir, c.args);
    EXPECT_EQ(run.exit_code, 2) << c.args << "\n" << run.err;
    EXPECT_NE(run.err.find(c.must_mention), std::string::npos) << run.err;
    EXPECT_TRUE(run.out.empty()) << run.out;
  }
  // The one-line rule, checked on a file error.
  const CliRun run = Evaluate(dir, "--poses=" + bad + " --truth=" + truth);
  EXPECT_EQ(run.err.find('\n'), run.err.size() - 1) << run.err;
}

TEST(EvaluateCli, PoseRowsWithoutTruthAreReported) {
  TempDir dir;
  const std::string poses = WritePoses(dir, "poses.csv", 0.0);
  const std::string truth = WriteText(
      dir.File("truth.csv"), "stamp,x,y,theta,status,rms,matched\n1700000000.049965,1.0,-0.5,0,1,0,5\n");
  const CliRun run = Evaluate(dir, "--json --poses=" + poses + " --truth=" + truth);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("\"without_truth\": 39,"), std::string::npos) << run.out;
  EXPECT_NE(run.err.find("39 of 40 pose rows have no truth row"), std::string::npos) << run.err;
}

}  // namespace
}  // namespace reflo
