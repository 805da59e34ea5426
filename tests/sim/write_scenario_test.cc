#include "reflo/sim/write_scenario.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "reflo/io/map_io.h"
#include "reflo/io/mount_io.h"
#include "reflo/io/odometry_csv.h"
#include "reflo/io/pose_csv.h"
#include "reflo/io/scan_log.h"

namespace reflo::sim {
namespace {

namespace fs = std::filesystem;

class WriteScenarioTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("reflo_sim_write_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  static std::string Slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  fs::path dir_;
};

TEST_F(WriteScenarioTest, WritesEveryFileAndTheyReadBack) {
  auto s = MakeScenario("mount_turns", {});
  ASSERT_TRUE(s.ok());
  ASSERT_TRUE(WriteScenario(*s, dir_.string(), 4).ok());
  for (const char* f : {"scans.log", "map.yaml", "init_map.yaml", "truth.csv", "true_map.yaml", "mount.yaml",
                        "true_mount.yaml", "odom.csv", "scenario.yaml"}) {
    EXPECT_TRUE(fs::is_regular_file(dir_ / f)) << f;
  }
  auto reader = ScanReader::Open((dir_ / "scans.log").string());
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  auto truth = ReadPoseCsv((dir_ / "truth.csv").string());
  ASSERT_TRUE(truth.ok()) << truth.status().message();
  ASSERT_EQ(truth->size(), 4u);
  Scan scan;
  int n = 0;
  while ((*reader)->Next(&scan).ok()) {
    ASSERT_LT(n, 4);
    EXPECT_EQ(scan.size(), 1440);
    // truth.csv stamps are the last-beam times (to the CSV's microseconds).
    EXPECT_NEAR((*truth)[n].stamp, scan.EndTime(), 2e-6);
    EXPECT_EQ((*truth)[n].status, NavStatus::kExcellent);
    EXPECT_GE((*truth)[n].matched, 3);
    ++n;
  }
  EXPECT_EQ(n, 4);
  auto map = ReadMap((dir_ / "map.yaml").string());
  ASSERT_TRUE(map.ok()) << map.status().message();
  EXPECT_EQ(map->reflectors.size(), s->map.reflectors.size());
  auto mount = ReadMount((dir_ / "mount.yaml").string());
  auto true_mount = ReadMount((dir_ / "true_mount.yaml").string());
  ASSERT_TRUE(mount.ok() && true_mount.ok());
  EXPECT_NEAR(true_mount->T_vehicle_lidar.theta, DegToRad(2.5), 1e-6);
  EXPECT_NEAR(mount->T_vehicle_lidar.theta, 0.0, 1e-12);
  auto odom = ReadOdometry((dir_ / "odom.csv").string());
  ASSERT_TRUE(odom.ok()) << odom.status().message();
  // Odometry covers the scans written: 4 scans = 0.2 s at 50 Hz.
  EXPECT_GE(odom->size(), 10u);
  EXPECT_LE(odom->back().stamp, truth->back().stamp + 0.02 + 1e-6);
  EXPECT_NE(Slurp(dir_ / "scenario.yaml").find("name: mount_turns"), std::string::npos);
}

TEST_F(WriteScenarioTest, SameSeedGivesIdenticalFiles) {
  ScenarioParams p;
  p.seed = 9;
  auto a = MakeScenario("displaced_20", p);
  auto b = MakeScenario("displaced_20", p);
  ASSERT_TRUE(a.ok() && b.ok());
  const fs::path da = dir_ / "a", db = dir_ / "b", dc = dir_ / "c";
  ASSERT_TRUE(WriteScenario(*a, da.string(), 3).ok());
  ASSERT_TRUE(WriteScenario(*b, db.string(), 3).ok());
  for (const char* f : {"scans.log", "map.yaml", "truth.csv", "true_map.yaml", "odom.csv", "scenario.yaml"}) {
    EXPECT_EQ(Slurp(da / f), Slurp(db / f)) << f;
  }
  p.seed = 10;
  auto c = MakeScenario("displaced_20", p);
  ASSERT_TRUE(c.ok());
  ASSERT_TRUE(WriteScenario(*c, dc.string(), 3).ok());
  EXPECT_NE(Slurp(da / "scans.log"), Slurp(dc / "scans.log"));
  EXPECT_NE(Slurp(da / "true_map.yaml"), Slurp(dc / "true_map.yaml"));  // other displacement directions
  EXPECT_EQ(Slurp(da / "map.yaml"), Slurp(dc / "map.yaml"));            // the nominal map
}

TEST_F(WriteScenarioTest, UnwritableFolderIsAnError) {
  auto s = MakeScenario("init_3", {});
  ASSERT_TRUE(s.ok());
  fs::create_directories(dir_);
  std::ofstream(dir_ / "file") << "x";
  const Status st = WriteScenario(*s, (dir_ / "file" / "sub").string(), 2);
  EXPECT_FALSE(st.ok());
  EXPECT_FALSE(WriteScenario(*s, "", 2).ok());
}

}  // namespace
}  // namespace reflo::sim
