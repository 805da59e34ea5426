// `reflo evaluate --truth=` with a plain stamp,x,y,theta file gives the same
// statistics as with the pose CSV it was cut from (interfaces.md section 9).
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "../reflo_cli.h"

namespace {

using reflo::testing::CliRun;

CliRun Reflo(const std::string& args) { return reflo::testing::RunReflo(args); }

TEST(EvaluateTruth, PlainFileGivesTheSameStatistics) {
  const std::string data = std::string(REFLO_SOURCE_DIR) + "/data/corridor_1.4";
  const std::string plain = ::testing::TempDir() + "plain_truth_" + std::to_string(getpid()) + ".csv";
  {
    std::ifstream in(data + "/truth.csv");
    std::ofstream out(plain);
    std::string line;
    std::getline(in, line);
    out << "stamp,x,y,theta\n";
    while (std::getline(in, line)) {  // the first four fields of each row
      std::stringstream row(line);
      std::string f[4];
      for (auto& s : f) std::getline(row, s, ',');
      out << f[0] << "," << f[1] << "," << f[2] << "," << f[3] << "\n";
    }
  }
  const std::string poses = " --json --poses=" + data + "/poses.csv --truth=";
  const CliRun full = Reflo("evaluate" + poses + data + "/truth.csv");
  const CliRun cut = Reflo("evaluate" + poses + plain);
  ASSERT_EQ(full.exit_code, 0) << full.output;
  ASSERT_EQ(cut.exit_code, 0) << cut.output;
  EXPECT_NE(cut.output.find("\"evaluated\": 20"), std::string::npos) << cut.output;
  // Identical but for the truth file's name.
  std::string expected = full.output;
  expected.replace(expected.find(data + "/truth.csv"), (data + "/truth.csv").size(), plain);
  EXPECT_EQ(cut.output, expected);

  std::ofstream(plain) << "stamp,x,y,theta\n1.0,2.0,3.0\n";
  const CliRun bad = Reflo("evaluate" + poses + plain);
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find(plain + ":2:"), std::string::npos) << bad.output;
  std::remove(plain.c_str());
}

}  // namespace
