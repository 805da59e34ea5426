// `reflo localize` as a process (interfaces.md section 1): exit codes, one-line
// errors, no partial output, one CSV row per scan.
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <unistd.h>

#include <gtest/gtest.h>

#include "reflo/core/fail_reason.h"
#include "synthetic_scan.h"

namespace reflo {
namespace {

class LocalizeCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "/reflo_localize_cli_" + std::to_string(getpid());
    ASSERT_EQ(std::system(("mkdir -p " + dir_).c_str()), 0);
    const ReflectorMap map = testing::HallMap();
    std::ofstream m(dir_ + "/map.yaml");
    m << "# reflo-map 1\nframe: map\nreflector_radius: 0.040\nreflectors:\n";
    for (const Reflector& r : map.reflectors) m << "  - {id: " << r.id << ", x: " << r.position.x() << ", y: " << r.position.y() << "}\n";
    m.close();
    testing::SyntheticScanner scanner;
    std::ofstream s(dir_ + "/scans.log");
    s.precision(9);
    s << "# reflo-scans 1\n";
    for (int i = 0; i < kScans; ++i) {
      const Scan scan = testing::MakeScan(scanner, map, Pose2(7.0 + 0.05 * i, 4.0, 0.0), Eigen::Vector3d(1.0, 0, 0),
                                          100.0 + 0.05 * i);
      s << scan.stamp << ' ' << scan.angle_min << ' ' << scan.angle_increment << ' ' << scan.time_increment << ' '
        << scan.size();
      for (double r : scan.ranges) s << ' ' << r;
      for (double v : scan.intensities) s << ' ' << v;
      s << '\n';
    }
  }
  void TearDown() override { if (!getenv("KEEP")) std::system(("rm -rf " + dir_).c_str()); }

  // Runs reflo with args; returns the exit status, stderr in *err.
  int Run(const std::string& args, std::string* err = nullptr, std::string* out = nullptr) {
    const std::string cmd = std::string(REFLO_BINARY) + " " + args + " >" + dir_ + "/stdout 2>" + dir_ + "/stderr";
    const int rc = std::system(cmd.c_str());
    if (err) *err = Slurp(dir_ + "/stderr");
    if (out) *out = Slurp(dir_ + "/stdout");
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  }
  static std::string Slurp(const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  bool Exists(const std::string& path) { return std::ifstream(path).good(); }
  std::string Common() { return "localize --map=" + dir_ + "/map.yaml --scans=" + dir_ + "/scans.log --poses_out=" + Out(); }
  std::string Out() { return dir_ + "/poses.csv"; }

  static constexpr int kScans = 12;
  std::string dir_;
};

int Lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

TEST_F(LocalizeCliTest, WritesOneRowPerScan) {
  std::string err;
  ASSERT_EQ(Run(Common(), &err), 0) << err;
  const std::string csv = Slurp(Out());
  EXPECT_EQ(csv.rfind("stamp,x,y,theta,status,rms,matched,detected,vx,vy,omega,cov_xx,cov_yy,cov_tt,reason\n", 0), 0u) << csv;
  EXPECT_EQ(Lines(csv), kScans + 1);
  EXPECT_NE(err.find(std::to_string(kScans) + " scans"), std::string::npos) << err;
  EXPECT_NE(err.find("scans/s"), std::string::npos) << err;
  EXPECT_NE(err.find("reasons: none\n"), std::string::npos) << err;  // every scan localized
  // Every row is a fix at the last-beam time; the vehicle drives 1 m/s along x.
  std::istringstream rows(csv);
  std::string header, row;
  std::getline(rows, header);
  for (int i = 0; i < kScans; ++i) {
    ASSERT_TRUE(std::getline(rows, row));
    double stamp, x, y, theta;
    int status;
    ASSERT_EQ(std::sscanf(row.c_str(), "%lf,%lf,%lf,%lf,%d", &stamp, &x, &y, &theta, &status), 5) << row;
    EXPECT_EQ(row.back(), ',') << "a localized row's reason is empty: " << row;
    EXPECT_GE(status, 1);
    EXPECT_LE(status, 3);
    EXPECT_NEAR(stamp, 100.05 + 0.05 * i, 1e-3);
    // The first scan has no velocity yet (no de-skew: the smeared scan gives
    // about the mid-scan pose, 26 mm behind) and the constant-velocity model
    // rings for a few scans after that biased start (measured 8 mm at scan 4);
    // from scan 6 on: measured <= 3.0 mm, margin to 6 mm.
    const double tol = i < 6 ? 0.03 : 0.006;
    EXPECT_NEAR(x, 7.05 + 0.05 * i, tol) << i;
    EXPECT_NEAR(y, 4.0, tol) << i;
    EXPECT_NEAR(theta, 0.0, 0.002) << i;
  }
}

// A scan log without a single reflector (a plain wall, 4 m, intensity far below
// extraction.min_intensity): no row can be localized, and every one must say why
// in the last column, with the summary counting those words.
// Passes once the localizer fills LocalizationResult::reason; until then its
// rows have an empty reason and the first expectation below fails.
TEST_F(LocalizeCliTest, EveryNotLocalizedRowSaysWhy) {
  const std::string scans = dir_ + "/no_reflectors.log";
  {
    std::ofstream s(scans);
    s.precision(12);
    s << "# reflo-scans 1\n";
    for (int i = 0; i < kScans; ++i) {
      s << 100.0 + 0.05 * i << ' ' << -kPi << ' ' << 2.0 * kPi / 1440 << ' ' << 0.05 / 1440 << " 1440";
      for (int k = 0; k < 1440; ++k) s << " 4.0";
      for (int k = 0; k < 1440; ++k) s << " 100";
      s << '\n';
    }
  }
  std::string err;
  ASSERT_EQ(Run("localize --map=" + dir_ + "/map.yaml --scans=" + scans + " --poses_out=" + Out(), &err), 0)
      << err;
  std::istringstream rows(Slurp(Out()));
  std::string header, row;
  std::getline(rows, header);
  ASSERT_EQ(header.substr(header.rfind(',') + 1), "reason") << header;
  int n = 0;
  uint64_t counts[kNumFailReasons] = {};
  while (std::getline(rows, row)) {
    ++n;
    int status = -1;
    double v[4];
    ASSERT_EQ(std::sscanf(row.c_str(), "%lf,%lf,%lf,%lf,%d", &v[0], &v[1], &v[2], &v[3], &status), 5) << row;
    EXPECT_TRUE(status == 0 || status == 4 || status == 5) << row;
    const std::string word = row.substr(row.rfind(',') + 1);
    EXPECT_FALSE(word.empty()) << "status " << status << " without a reason: " << row;
    const std::optional<FailReason> reason = ParseFailReason(word);
    ASSERT_TRUE(reason.has_value()) << word;
    ++counts[FailReasonCode(*reason)];
  }
  EXPECT_EQ(n, kScans);
  // The summary counts what the CSV says.
  std::string expected = "reasons:";
  for (FailReason r : kAllFailReasons) {
    if (r == FailReason::kNone || counts[FailReasonCode(r)] == 0) continue;
    expected += std::string(" ") + ToString(r) + "=" + std::to_string(counts[FailReasonCode(r)]);
  }
  if (expected == "reasons:") expected += " none";
  EXPECT_NE(err.find(expected + "\n"), std::string::npos) << expected << "\n" << err;
}

TEST_F(LocalizeCliTest, UsageErrorsExitTwoWithoutOutput) {
  std::string err;
  EXPECT_EQ(Run("localize --scans=" + dir_ + "/scans.log --poses_out=" + Out(), &err), 2);
  EXPECT_NE(err.find("--map"), std::string::npos);
  EXPECT_EQ(Lines(err), 1) << err;
  EXPECT_EQ(Run(Common() + " --initial_pose=1,2", &err), 2);
  EXPECT_NE(err.find("initial_pose"), std::string::npos);
  EXPECT_EQ(Run(Common() + " --scan_rate_hz=-5", &err), 2);
  EXPECT_EQ(Run(Common() + " --format=xml", &err), 2);
  EXPECT_EQ(Run(Common() + " --no_such_flag=1", &err), 2);
  EXPECT_FALSE(Exists(Out()));
}

TEST_F(LocalizeCliTest, BadFilesExitTwoAndLeaveNoPartialOutput) {
  std::string err;
  EXPECT_EQ(Run("localize --map=" + dir_ + "/missing.yaml --scans=" + dir_ + "/scans.log --poses_out=" + Out(), &err), 2);
  EXPECT_EQ(Lines(err), 1) << err;
  std::ofstream(dir_ + "/bad.yaml") << "matching: {gate_sigma: wide}\n";
  EXPECT_EQ(Run(Common() + " --config=" + dir_ + "/bad.yaml", &err), 2);
  EXPECT_NE(err.find("bad.yaml:1"), std::string::npos) << err;
  // A scan log that breaks on its 4th scan: rows for 3 scans must not appear.
  std::string log = Slurp(dir_ + "/scans.log");
  size_t pos = 0;
  for (int i = 0; i < 4; ++i) pos = log.find('\n', pos) + 1;
  log.insert(pos, "1.0 2.0 oops\n");
  std::ofstream(dir_ + "/scans.log") << log;
  EXPECT_EQ(Run(Common(), &err), 2);
  EXPECT_NE(err.find("scans.log:5"), std::string::npos) << err;
  EXPECT_FALSE(Exists(Out()));
  // An existing output is not overwritten by a failed run.
  std::ofstream(Out()) << "keep\n";
  EXPECT_EQ(Run(Common(), &err), 2);
  EXPECT_EQ(Slurp(Out()), "keep\n");
}

TEST_F(LocalizeCliTest, InitialPoseAndPrintConfig) {
  std::string err, out;
  ASSERT_EQ(Run(Common() + " --initial_pose=7.0,4.0,0.6", &err), 0) << err;
  EXPECT_EQ(Lines(Slurp(Out())), kScans + 1);
  ASSERT_EQ(Run("localize --print_config", &err, &out), 0) << err;
  EXPECT_NE(out.find("matching:\n"), std::string::npos);
  EXPECT_NE(out.find("  gate_sigma: "), std::string::npos);
}

}  // namespace
}  // namespace reflo
