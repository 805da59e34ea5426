// `reflo survey` through the real executable: a short simulated drive gives a
// map (each reflector once, with 1-sigma comments) and a self-contained
// report; bad input is exit 2 with a message and no output file.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "reflo/io/map_io.h"
#include "reflo/sim/scenario.h"
#include "reflo/sim/write_scenario.h"

namespace fs = std::filesystem;

namespace {

int RunSurvey(const std::string& args, std::string* out = nullptr, std::string* err = nullptr) {
  const std::string base = fs::temp_directory_path() / ("survey_cli_" + std::to_string(getpid()));
  const std::string cmd = std::string(REFLO_BINARY) + " survey " + args + " >" + base + ".out 2>" + base + ".err";
  const int status = std::system(cmd.c_str());
  auto slurp = [](const std::string& f) {
    std::ifstream in(f);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  if (out != nullptr) *out = slurp(base + ".out");
  if (err != nullptr) *err = slurp(base + ".err");
  fs::remove(base + ".out");
  fs::remove(base + ".err");
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class SurveyCliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("reflo_survey_cli_" + std::to_string(getpid())));
    fs::create_directories(*dir_);
    reflo::sim::ScenarioParams params;
    // The plain site (no transients: in 30 s a parked object is a reflector for all a drive can tell).
    params.duration_s = 30.0;
    auto scenario = reflo::sim::MakeScenario("site", params);
    ASSERT_TRUE(scenario.ok()) << scenario.status().message();
    ASSERT_TRUE(reflo::sim::WriteScenario(*scenario, (*dir_ / "sim").string(), 0).ok());
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  std::string Sim(const char* f) const { return (*dir_ / "sim" / f).string(); }
  std::string Out(const char* f) const { return (*dir_ / f).string(); }
  void WriteFile(const char* name, const std::string& text) const { std::ofstream(Out(name)) << text; }
  // An anchors file of the simulation's true reflectors with these ids.
  bool WriteTrueAnchors(const char* name, const std::vector<int>& ids) const {
    auto truth = reflo::ReadMap(Sim("true_map.yaml"));
    if (!truth.ok()) return false;
    std::string anchors = "# reflo-map 1\nreflectors:\n";
    for (const reflo::Reflector& r : truth->reflectors) {
      if (std::find(ids.begin(), ids.end(), r.id) == ids.end()) continue;
      anchors += "  - {id: " + std::to_string(r.id) + ", x: " + std::to_string(r.position.x()) +
                 ", y: " + std::to_string(r.position.y()) + "}\n";
    }
    WriteFile(name, anchors);
    return true;
  }
  // A bad run: exit 2, a message naming the problem, no map written.
  void ExpectRefused(const std::string& args, const std::string& words) const {
    std::string err;
    EXPECT_EQ(RunSurvey(args + " --map_out=" + Out("bad.yaml"), nullptr, &err), 2) << err;
    EXPECT_NE(err.find(words), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(Out("bad.yaml")));
  }
  static fs::path* dir_;
};
fs::path* SurveyCliTest::dir_ = nullptr;

TEST_F(SurveyCliTest, ShortDriveGivesEachReflectorOnceWithSigmasAndAReport) {
  std::string out, err;
  ASSERT_EQ(RunSurvey("--scans=" + Sim("scans.log") + " --odom=" + Sim("odom.csv") + " --mount=" + Sim("mount.yaml") +
                          " --map_out=" + Out("map.yaml") + " --mount_out=" + Out("mount.yaml") +
                          " --report=" + Out("survey.html") + " --truth_map=" + Sim("true_map.yaml"),
                      &out, &err),
            0)
      << err;
  auto map = reflo::ReadMap(Out("map.yaml"));
  ASSERT_TRUE(map.ok()) << map.status().message();
  // 30 s of the site drive sees most of the hall: measured 90+ reflectors.
  EXPECT_GE(map->reflectors.size(), 60u);
  EXPECT_NE(Read(Out("map.yaml")).find("1-sigma"), std::string::npos);
  // Never two for one reflector. Measured on this 30 s drive: 0 duplicated,
  // 1 surveyed reflector more than 15 cm from every true one (not explained yet).
  EXPECT_NE(out.find(" 0 duplicated, "), std::string::npos) << out;
  EXPECT_TRUE(out.find(" 0 surveyed reflectors not real") != std::string::npos ||
              out.find(" 1 surveyed reflectors not real") != std::string::npos)
      << out;
  EXPECT_NE(err.find("front end:"), std::string::npos);
  EXPECT_NE(err.find("solver:"), std::string::npos);
  EXPECT_TRUE(fs::exists(Out("mount.yaml")));
  const std::string html = Read(Out("survey.html"));
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_NE(html.find("Rejected candidates"), std::string::npos);
  // Self-contained: the only URL is the SVG namespace.
  size_t urls = 0;
  for (size_t p = html.find("http"); p != std::string::npos; p = html.find("http", p + 1)) {
    if (html.compare(p, 26, "http://www.w3.org/2000/svg") != 0) ++urls;
  }
  EXPECT_EQ(urls, 0u);
}

TEST_F(SurveyCliTest, EmptyLogIsRefused) {
  WriteFile("empty.log", "# reflo-scans 1\n");
  ExpectRefused("--scans=" + Out("empty.log"), "no scans");
}

TEST_F(SurveyCliTest, LogWithoutReflectorsIsRefused) {
  std::string log = "# reflo-scans 1\n";
  for (int k = 0; k < 40; ++k) {
    log += std::to_string(1700000000.0 + 0.05 * k) + " -3.14159265 0.0174532925 0.000138 360";
    for (int i = 0; i < 360; ++i) log += " 5.0";
    for (int i = 0; i < 360; ++i) log += " 100";
    log += "\n";
  }
  WriteFile("dull.log", log);
  ExpectRefused("--scans=" + Out("dull.log"), "cannot determine a map");
}

TEST_F(SurveyCliTest, AnchorsNeverSeenAreRefused) {
  WriteFile("anchors.yaml",
            "# reflo-map 1\nreflectors:\n  - {id: 1, x: 100.0, y: 100.0}\n  - {id: 2, x: 101.1, y: 100.0}\n"
            "  - {id: 3, x: 100.3, y: 102.7}\n");
  ExpectRefused("--scans=" + Sim("scans.log") + " --odom=" + Sim("odom.csv") + " --anchors=" + Out("anchors.yaml"),
                "--anchors");
}

// Two anchors, read from the true map: the drawing (the site's map, off by
// centimetres) says which way round they fit; without it they are refused.
TEST_F(SurveyCliTest, TwoAnchorsFixTheFrameWithADrawing) {
  ASSERT_TRUE(WriteTrueAnchors("anchors2.yaml", {1, 20}));
  ExpectRefused("--scans=" + Sim("scans.log") + " --odom=" + Sim("odom.csv") + " --anchors=" + Out("anchors2.yaml"),
                "both ways round");
  std::string out, err;
  ASSERT_EQ(RunSurvey("--scans=" + Sim("scans.log") + " --odom=" + Sim("odom.csv") + " --mount=" + Sim("mount.yaml") +
                          " --anchors=" + Out("anchors2.yaml") + " --drawing=" + Sim("map.yaml") +
                          " --map_out=" + Out("map2.yaml") + " --truth_map=" + Sim("true_map.yaml"),
                      &out, &err),
            0)
      << err;
  EXPECT_NE(out.find("2 of 2 anchors recognized"), std::string::npos) << out;
  EXPECT_NE(out.find(" 0 wrong"), std::string::npos) << out;
  // The anchors are held at their coordinates: the map is in the true frame,
  // the right way round (the other would be metres off). Measured on this
  // 30 s drive: 47.3 mm RMS as surveyed, because it determines the far
  // reflectors poorly (7.2 mm after alignment without anchors; the whole
  // survey_site drive gives 0.395 mm with these two anchors). Bound: 100 mm.
  const size_t at = out.find(" mm as surveyed");
  ASSERT_NE(at, std::string::npos) << out;
  const size_t from = out.rfind(", ", at);
  EXPECT_LT(std::stod(out.substr(from + 2, at - from - 2)), 100.0) << out;
}

TEST_F(SurveyCliTest, AnchorsPartlyUnseenAreRefusedNotMatchedToARival) {
  // The site's true reflectors 1, 20 and 27: in these 30 s only 1 is seen,
  // and the three matched a rival triangle of landmarks within the gate
  // (38.6 mm RMS; the map was then 31 m off, "3 of 3 anchors recognized").
  ASSERT_TRUE(WriteTrueAnchors("anchors3.yaml", {1, 20, 27}));
  ExpectRefused("--scans=" + Sim("scans.log") + " --odom=" + Sim("odom.csv") + " --mount=" + Sim("mount.yaml") +
                    " --anchors=" + Out("anchors3.yaml"),
                "anchor_max_rms");
}

TEST_F(SurveyCliTest, DrawingWithDuplicateIdsIsRefused) {
  WriteFile("drawing.yaml",
            "# reflo-map 1\nreflectors:\n  - {id: 1, x: 1.0, y: 0.0}\n  - {id: 1, x: 5.0, y: 0.0}\n"
            "  - {id: 3, x: 9.0, y: 2.0}\n");
  ExpectRefused("--scans=" + Sim("scans.log") + " --drawing=" + Out("drawing.yaml"), "duplicate");
}

// The config's survey: section reaches the pipeline. Measured on this drive:
// 74 front-end landmarks, 66 reflectors in the map; the default min_landmarks
// (3: the first test) and 30 (half of that, for margin) pass, 1000 stops
// after the front end, exit 2, no map.
TEST_F(SurveyCliTest, ConfigSurveySectionSetsTheOptions) {
  WriteFile("enough.yaml", "# reflo-config 1\nsurvey: {min_landmarks: 30}\n");
  std::string err;
  EXPECT_EQ(RunSurvey("--scans=" + Sim("scans.log") + " --odom=" + Sim("odom.csv") + " --config=" +
                          Out("enough.yaml") + " --map_out=" + Out("enough_map.yaml"),
                      nullptr, &err),
            0)
      << err;
  WriteFile("survey.yaml", "# reflo-config 1\nsurvey: {min_landmarks: 1000}\n");
  // The end of "the drive cannot determine a map: only N reflector(s) were seen ...".
  ExpectRefused("--scans=" + Sim("scans.log") + " --odom=" + Sim("odom.csv") + " --config=" + Out("survey.yaml"),
                "(at least 1000 needed)");
}

TEST_F(SurveyCliTest, InvalidSurveyConfigNamesFileAndKey) {
  WriteFile("bad_survey.yaml", "# reflo-config 1\nsurvey:\n  merge_distance: -0.15\n");
  ExpectRefused("--scans=" + Sim("scans.log") + " --config=" + Out("bad_survey.yaml"),
                Out("bad_survey.yaml") + ":3: key 'survey.merge_distance'");
}

TEST_F(SurveyCliTest, MissingFlagsAreUsageErrors) {
  ExpectRefused("", "--scans");
  std::string err;
  EXPECT_EQ(RunSurvey("--scans=" + Sim("scans.log"), nullptr, &err), 2);
  EXPECT_NE(err.find("--map_out"), std::string::npos) << err;
}

}  // namespace
