// `reflo soak` (issue 14, section 3): a short drive passes its own acceptance
// checks and prints its rows; bad usage is exit 2. The 72-hour run itself is
// tools/soak.sh, measured in the README.
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "../reflo_cli.h"

namespace {

using reflo::testing::CliRun;

CliRun Reflo(const std::string& args) { return reflo::testing::RunReflo(args); }

TEST(SoakCli, AShortDrivePassesAndWritesItsRows) {
  // 110,000 scans: a row at 100,000, the warm-up, and one at the end that is judged against it;
  // 1.5 simulated hours, so the hour comparison is not judged.
  const std::string csv = ::testing::TempDir() + "/soak_rows.csv";
  const CliRun run = Reflo("soak --soak_scans=110000 --soak_out=" + csv);
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("| 100000 | 1.39 |"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("false confidence: 0: ok"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("status 4/5 after the first fix: 0: ok"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("330000 frames"), std::string::npos) << run.output;  // 3 SORLA frames per scan
  std::ifstream in(csv);
  std::string header, line;
  ASSERT_TRUE(std::getline(in, header));
  EXPECT_EQ(header.rfind("scans,sim_hours,rss_mb,", 0), 0u) << header;
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 2);
}

TEST(SoakCli, BadUsageIsExit2) {
  EXPECT_EQ(Reflo("soak --soak_scans=0").exit_code, 2);
  EXPECT_EQ(Reflo("soak --seed=-1").exit_code, 2);
}

}  // namespace
