// `reflo simulate` as a user runs it: exit codes and the files it writes.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "../reflo_cli.h"

namespace {

namespace fs = std::filesystem;

using Result = reflo::testing::CliRun;

Result RunReflo(const std::string& args) { return reflo::testing::RunReflo(args); }

class SimulateCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("reflo_simulate_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(SimulateCliTest, UnknownScenarioIsExit2ListingTheNames) {
  const Result r = RunReflo("simulate --scenario=nope --out_dir=" + dir_.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("corridor_0.4"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("warehouse"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "scans.log"));
}

TEST_F(SimulateCliTest, BadValuesAreExit2) {
  EXPECT_EQ(RunReflo("simulate --scenario=init_3 --position=12 --out_dir=" + dir_.string()).exit_code, 2);
  EXPECT_EQ(RunReflo("simulate --scenario=corridor --speed=-1 --out_dir=" + dir_.string()).exit_code, 2);
  EXPECT_EQ(RunReflo("simulate --scenario=corridor --displacement_mm=-3 --out_dir=" + dir_.string()).exit_code, 2);
  EXPECT_EQ(RunReflo("simulate --scenario=corridor").exit_code, 2);  // no --out_dir
  EXPECT_EQ(RunReflo("simulate --out_dir=" + dir_.string()).exit_code, 2);  // no --scenario
  EXPECT_EQ(RunReflo("simulate --scenario=corridor --bogus=1 --out_dir=" + dir_.string()).exit_code, 2);
}

TEST_F(SimulateCliTest, WritesTheScenarioFiles) {
  const Result r = RunReflo("simulate --scenario=displaced_10 --seed=3 --max_scans=5 --displacement_mm=12 --out_dir=" +
                       dir_.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"scans.log", "map.yaml", "init_map.yaml", "truth.csv", "true_map.yaml", "mount.yaml",
                        "true_mount.yaml", "odom.csv", "scenario.yaml"}) {
    EXPECT_TRUE(fs::is_regular_file(dir_ / f)) << f;
  }
  EXPECT_NE(r.output.find("5 scans"), std::string::npos) << r.output;
}

}  // namespace
