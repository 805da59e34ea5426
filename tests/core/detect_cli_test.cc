// `reflo detect` as a process: the detections CSV on a simulated scene with
// known reflector positions and on a real recording, --summary, bad usage
// and bad input (exit 2, no output file).
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "synthetic_scan.h"

namespace reflo {
namespace {

constexpr const char* kHeader =
    "stamp,scan,first_beam,num_beams,range,bearing,x,y,radius_fit,peak_intensity,fit_rms,accepted,reject_reason";

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::vector<std::string>> Rows(const std::string& csv) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream l(line);
    while (std::getline(l, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.push_back("");
    rows.push_back(cells);
  }
  return rows;
}

class DetectCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "/reflo_detect_cli_" + std::to_string(getpid());
    ASSERT_EQ(std::system(("mkdir -p " + dir_).c_str()), 0);
  }
  void TearDown() override {
    if (!getenv("KEEP")) std::system(("rm -rf " + dir_).c_str());
  }
  int Run(const std::string& args, std::string* err = nullptr, std::string* out = nullptr) {
    const std::string cmd = std::string(REFLO_BINARY) + " " + args + " >" + dir_ + "/stdout 2>" + dir_ + "/stderr";
    const int rc = std::system(cmd.c_str());
    if (err) *err = Slurp(dir_ + "/stderr");
    if (out) *out = Slurp(dir_ + "/stdout");
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  }
  // The path of a real UST-30LX log, or "" when shared/ is absent.
  static std::string RealLog(const std::string& name) {
    const std::string log = std::string(REFLO_SHARED_DIR) + "/real/hokuyo_ust30lx/logs/" + name + "/scans.log";
    struct stat st;
    return stat(log.c_str(), &st) == 0 ? log : "";
  }
  // `detect --summary` with the map's radius (45 mm) and otherwise defaults.
  void DetectWithTheMapsRadius(const std::string& log, std::string* out) {
    std::ofstream(dir_ + "/r45.yaml") << "extraction: {reflector_radius: 0.045}\n";
    std::string err;
    ASSERT_EQ(Run("detect --scans=" + log + " --detections_out=" + dir_ + "/det.csv --summary --config=" + dir_ +
                      "/r45.yaml",
                  &err, out),
              0)
        << err;
  }
  // The summary's line on the returns that `window` ("[0.40, 30.0] m") hides:
  // the brightest one's intensity and range.
  static void BrightestHidden(const std::string& out, const std::string& window, double* intensity, double* range) {
    const size_t at = out.find("outside the range window " + window + ": ");
    ASSERT_NE(at, std::string::npos) << out;
    const size_t brightest = out.find("the brightest ", at);
    ASSERT_NE(brightest, std::string::npos) << out;
    ASSERT_EQ(std::sscanf(out.c_str() + brightest, "the brightest %lf at %lf m", intensity, range), 2) << out;
  }
  std::string dir_;
};

TEST_F(DetectCliTest, SimulatedSceneGivesTheKnownReflectorsInTheLidarFrame) {
  const ReflectorMap map = testing::HallMap();
  testing::SyntheticScanner scanner;  // background circle at 25 m, intensity 200; reflectors 3000
  const Pose2 T_map_lidar(7.0, 4.0, 0.3);
  std::ofstream s(dir_ + "/scans.log");
  s.precision(12);
  s << "# reflo-scans 1\n";
  constexpr int kScans = 3;
  for (int i = 0; i < kScans; ++i) {
    const Scan scan = testing::MakeScan(scanner, map, T_map_lidar, Eigen::Vector3d::Zero(), 10.0 + 0.05 * i);
    s << scan.stamp << ' ' << scan.angle_min << ' ' << scan.angle_increment << ' ' << scan.time_increment << ' '
      << scan.size();
    for (double r : scan.ranges) s << ' ' << r;
    for (double v : scan.intensities) s << ' ' << v;
    s << '\n';
  }
  s.close();
  // The synthetic reflectors are flat-bright (no incidence profile), which the
  // Gaussian centre is not made for; the circle fit is exact on them.
  std::ofstream(dir_ + "/circle.yaml") << "extraction: {centre_method: circle_fit}\n";
  std::string err, out;
  ASSERT_EQ(Run("detect --scans=" + dir_ + "/scans.log --detections_out=" + dir_ + "/det.csv --summary --config=" +
                    dir_ + "/circle.yaml",
                &err, &out),
            0)
      << err;
  const std::string csv = Slurp(dir_ + "/det.csv");
  ASSERT_EQ(csv.rfind(std::string(kHeader) + "\n", 0), 0u) << csv.substr(0, 200);
  // Every map reflector in range (all within 25 m here) and not hidden behind another.
  int accepted = 0;
  for (const auto& row : Rows(csv)) {
    ASSERT_EQ(row.size(), 13u);
    if (row[11] != "1") continue;
    ++accepted;
    EXPECT_EQ(row[12], "");
    const Eigen::Vector2d p_lidar(std::stod(row[6]), std::stod(row[7]));
    const Eigen::Vector2d p_map = T_map_lidar * p_lidar;
    double best = 1e9;
    for (const Reflector& r : map.reflectors) best = std::min(best, (p_map - r.position).norm());
    // Ideal rays hit 40 mm cylinders at 7-11 m with 2-4 beams: measured up to 14 mm
    // (the same with a fixed threshold of 800), margin to 20 mm.
    EXPECT_LT(best, 0.020) << "row at " << p_map.transpose();
    EXPECT_NEAR(std::hypot(p_lidar.x(), p_lidar.y()), std::stod(row[4]), 1e-5);
  }
  EXPECT_EQ(accepted % kScans, 0);
  EXPECT_GE(accepted / kScans, 10);  // 12 in the map; measured: all 12 every scan
  EXPECT_NE(out.find("threshold (automatic)"), std::string::npos) << out;
  EXPECT_NE(out.find("detections per scan:"), std::string::npos) << out;
  EXPECT_NE(out.find("background"), std::string::npos) << out;
  EXPECT_NE(err.find(std::to_string(kScans) + " scans"), std::string::npos) << err;
  EXPECT_EQ(out.find("outside the range window"), std::string::npos) << out;

  // A range window that hides the reflectors beyond 9 m: the summary says so
  // and names the brightest hidden return (the 25 m background is dim).
  std::ofstream(dir_ + "/near.yaml") << "extraction: {centre_method: circle_fit, max_range: 9}\n";
  ASSERT_EQ(Run("detect --scans=" + dir_ + "/scans.log --detections_out=" + dir_ + "/det.csv --summary --config=" +
                    dir_ + "/near.yaml",
                &err, &out),
            0)
      << err;
  double intensity = 0.0, range = 0.0;
  ASSERT_NO_FATAL_FAILURE(BrightestHidden(out, "[0.40, 9.0] m", &intensity, &range));
  EXPECT_GE(intensity, 3000.0);
  EXPECT_GT(range, 9.0);
  EXPECT_LT(range, 12.0);
}

TEST_F(DetectCliTest, RealRecordingOneDetectionPerScanAtTheMeasuredRange) {
  const std::string log = RealLog("ref_909");
  if (log.empty()) GTEST_SKIP() << "shared/ real recordings not found (" << REFLO_SHARED_DIR << "/real)";
  std::string out;
  ASSERT_NO_FATAL_FAILURE(DetectWithTheMapsRadius(log, &out));
  int accepted = 0;
  double sum = 0.0;
  for (const auto& row : Rows(Slurp(dir_ + "/det.csv"))) {
    if (row[11] != "1") continue;
    ++accepted;
    sum += std::stod(row[4]);
  }
  EXPECT_EQ(accepted, 296);  // 296 scans, measured: one each
  EXPECT_NEAR(sum / accepted, 0.909, 0.003);  // measured 908.3 mm
  EXPECT_NE(out.find("1: 296 scans"), std::string::npos) << out;
  EXPECT_EQ(out.find("outside the range window"), std::string::npos) << out;
}

TEST_F(DetectCliTest, RealRecordingInsideMinRangeSaysWhereTheReflectorWent) {
  // The reflector's centre at 0.40 m: its near face (0.355 m) is inside the
  // default min_range (0.4 m), so nothing bright is a candidate.
  const std::string log = RealLog("bs_exp_400");
  if (log.empty()) GTEST_SKIP() << "shared/ real recordings not found (" << REFLO_SHARED_DIR << "/real)";
  std::string out;
  ASSERT_NO_FATAL_FAILURE(DetectWithTheMapsRadius(log, &out));
  double intensity = 0.0, range = 0.0;
  ASSERT_NO_FATAL_FAILURE(BrightestHidden(out, "[0.40, 30.0] m", &intensity, &range));
  // Measured: 12,434 at 0.361 m (the reflector peaks at 12-21k, the rest of
  // the scene at 2.4-3.4k).
  EXPECT_GT(intensity, 10000.0);
  EXPECT_NEAR(range, 0.36, 0.01);
}

TEST_F(DetectCliTest, BadUsageAndBadInputAreExitTwoWithoutOutput) {
  std::string err;
  EXPECT_EQ(Run("detect --detections_out=" + dir_ + "/det.csv", &err), 2);
  EXPECT_NE(err.find("--scans"), std::string::npos) << err;
  EXPECT_EQ(Run("detect --scans=" + dir_ + "/none.log", &err), 2);
  EXPECT_NE(err.find("--detections_out"), std::string::npos) << err;
  std::ofstream(dir_ + "/bad.log") << "# reflo-scans 1\n1.0 0.0 0.01 0.0001 3 1 2\n";
  EXPECT_EQ(Run("detect --scans=" + dir_ + "/bad.log --detections_out=" + dir_ + "/det.csv", &err), 2);
  EXPECT_NE(err.find("bad.log"), std::string::npos) << err;
  EXPECT_FALSE(std::ifstream(dir_ + "/det.csv").good());  // no partial output
  std::ofstream(dir_ + "/bad.yaml") << "extraction: {profile: hokuyo}\n";
  EXPECT_EQ(Run("detect --scans=" + dir_ + "/bad.log --detections_out=" + dir_ + "/det.csv --config=" + dir_ +
                    "/bad.yaml",
                &err),
            2);
  EXPECT_NE(err.find("profile"), std::string::npos) << err;
  EXPECT_EQ(Run("detect --scans=" + dir_ + "/bad.log --detections_out=" + dir_ + "/det.csv --map=x.yaml", &err), 2);
}

}  // namespace
}  // namespace reflo
