// `reflo refine` through the real executable: bad input is exit 2 with no
// output file; a good run writes the map, the mount and a self-contained report.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "reflo/sim/scenario.h"
#include "reflo/sim/write_scenario.h"

namespace fs = std::filesystem;

namespace {

int RunRefine(const std::string& args, std::string* err = nullptr) {
  const std::string err_file = fs::temp_directory_path() / ("refine_cli_err_" + std::to_string(getpid()));
  const std::string cmd = std::string(REFLO_BINARY) + " refine " + args + " >/dev/null 2>" + err_file;
  const int status = std::system(cmd.c_str());
  if (err != nullptr) {
    std::ifstream in(err_file);
    std::stringstream ss;
    ss << in.rdbuf();
    *err = ss.str();
  }
  fs::remove(err_file);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class RefineCliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("reflo_refine_cli_" + std::to_string(getpid())));
    fs::create_directories(*dir_);
    reflo::sim::ScenarioParams params;
    auto scenario = reflo::sim::MakeScenario("displaced_30", params);
    ASSERT_TRUE(scenario.ok()) << scenario.status().message();
    // 400 scans (20 s): enough to refine, short under the sanitizers.
    ASSERT_TRUE(reflo::sim::WriteScenario(*scenario, (*dir_ / "sim").string(), 400).ok());
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  std::string Sim(const char* f) const { return (*dir_ / "sim" / f).string(); }
  std::string Out(const char* f) const { return (*dir_ / f).string(); }
  std::string Outputs() const { return " --map_out=" + Out("map_out.yaml") + " --mount_out=" + Out("mount_out.yaml"); }
  void ExpectNoOutputs() const {
    EXPECT_FALSE(fs::exists(Out("map_out.yaml")));
    EXPECT_FALSE(fs::exists(Out("mount_out.yaml")));
    EXPECT_FALSE(fs::exists(Out("report.html")));
  }
  void TearDown() override {
    fs::remove(Out("map_out.yaml"));
    fs::remove(Out("mount_out.yaml"));
    fs::remove(Out("report.html"));
  }
  static fs::path* dir_;
};

fs::path* RefineCliTest::dir_ = nullptr;

TEST_F(RefineCliTest, EmptyLogIsExit2WithoutOutput) {
  std::ofstream(Out("empty.log")).close();
  std::string err;
  EXPECT_EQ(RunRefine("--map=" + Sim("map.yaml") + " --scans=" + Out("empty.log") + Outputs() + " --report=" +
                    Out("report.html"),
                &err),
            2);
  EXPECT_NE(err.find("empty.log"), std::string::npos) << err;
  ExpectNoOutputs();
}

TEST_F(RefineCliTest, CorruptedLogIsExit2AndLeavesAnExistingOutputAlone) {
  // The first 50 scans, then a line with a missing field.
  std::ifstream in(Sim("scans.log"));
  std::ofstream out(Out("corrupt.log"));
  std::string line;
  for (int i = 0; i < 52 && std::getline(in, line); ++i) out << line << "\n";
  std::getline(in, line);
  out << line.substr(0, line.rfind(' ')) << "\n";
  out.close();
  { std::ofstream(Out("map_out.yaml")) << "precious\n"; }
  std::string err;
  EXPECT_EQ(RunRefine("--map=" + Sim("map.yaml") + " --scans=" + Out("corrupt.log") + Outputs(), &err), 2);
  EXPECT_NE(err.find("corrupt.log:"), std::string::npos) << err;
  EXPECT_EQ(Read(Out("map_out.yaml")), "precious\n");
  EXPECT_FALSE(fs::exists(Out("mount_out.yaml")));
}

TEST_F(RefineCliTest, BadFlagsAreExit2) {
  const std::string base = "--map=" + Sim("map.yaml") + " --scans=" + Sim("scans.log");
  EXPECT_EQ(RunRefine(base), 2);  // no outputs named
  EXPECT_EQ(RunRefine(base + Outputs() + " --fixed=1,x"), 2);
  EXPECT_EQ(RunRefine(base + Outputs() + " --odom=a.csv,b.csv"), 2);
  EXPECT_EQ(RunRefine(base + Outputs() + " --fixed=1"), 2);  // one fixed reflector cannot fix the rotation
  EXPECT_EQ(RunRefine(base + Outputs() + " --fixed=1,99999"), 2);
  EXPECT_EQ(RunRefine("--map=" + Out("missing.yaml") + " --scans=" + Sim("scans.log") + Outputs()), 2);
  ExpectNoOutputs();
}

TEST_F(RefineCliTest, BadRefineConfigIsExit2WithoutOutput) {
  const std::string config = Out("refine.yaml");
  std::ofstream(config) << "refine:\n  map_sigma: 0.05\n  max_rounds: 0\n";
  std::string err;
  EXPECT_EQ(RunRefine("--map=" + Sim("map.yaml") + " --scans=" + Sim("scans.log") + Outputs() + " --config=" + config,
                      &err),
            2);
  EXPECT_NE(err.find("refine.yaml:3: key 'refine.max_rounds'"), std::string::npos) << err;
  ExpectNoOutputs();
  fs::remove(config);
}

TEST_F(RefineCliTest, GoodRunWritesMapMountAndSelfContainedReport) {
  std::string err;
  ASSERT_EQ(RunRefine("--map=" + Sim("map.yaml") + " --scans=" + Sim("scans.log") + " --mount=" + Sim("mount.yaml") +
                    " --odom=" + Sim("odom.csv") + " --truth=" + Sim("truth.csv") + Outputs() + " --report=" +
                    Out("report.html") + " --fixed=1,2,10,11",
                &err),
            0)
      << err;
  EXPECT_NE(Read(Out("map_out.yaml")).find("# reflo-map 1"), std::string::npos);
  const std::string mount = Read(Out("mount_out.yaml"));
  EXPECT_NE(mount.find("# reflo-mount 1"), std::string::npos);
  // A straight corridor: the mount position is held and the file says so.
  EXPECT_NE(mount.find("held at its prior"), std::string::npos) << mount;
  const std::string html = Read(Out("report.html"));
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_NE(html.find("position error vs truth"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("src="), std::string::npos);
  EXPECT_NE(err.find("iteration"), std::string::npos);  // progress on stderr
}

}  // namespace
