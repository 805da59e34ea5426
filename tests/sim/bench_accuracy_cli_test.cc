// `reflo bench-accuracy` as an engineer runs it while iterating: --only,
// --seeds, the two tables' shape and the blind-stretch episodes (which the
// truth alone decides, whatever the localizer does).
#include <sys/wait.h>

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../reflo_cli.h"

namespace {

using Result = reflo::testing::CliRun;

Result RunReflo(const std::string& args) { return reflo::testing::RunReflo(args, /*merge_stderr=*/false); }

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

// The cells of a Markdown table row.
std::vector<std::string> Cells(const std::string& row) {
  std::vector<std::string> cells;
  std::stringstream in(row);
  std::string cell;
  std::getline(in, cell, '|');  // before the first bar
  while (std::getline(in, cell, '|')) {
    const size_t a = cell.find_first_not_of(' '), b = cell.find_last_not_of(' ');
    cells.push_back(a == std::string::npos ? "" : cell.substr(a, b - a + 1));
  }
  return cells;
}

TEST(BenchAccuracyCliTest, OnlyAndSeedsGiveBothTablesForJustThoseRows) {
  const Result r = RunReflo("bench-accuracy --only=corridor_exit,turn_ramps --seeds=1,2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<std::string> lines = Lines(r.output);
  std::vector<std::vector<std::string>> tracking;
  int paper_rows = 0;
  bool in_tracking = false;
  for (const std::string& l : lines) {
    if (l.rfind("| scenario | odometry |", 0) == 0) in_tracking = true;
    if (l.rfind("|", 0) != 0 || l.rfind("|---", 0) == 0 || l.rfind("| experiment", 0) == 0 ||
        l.rfind("| scenario", 0) == 0) {
      continue;
    }
    if (in_tracking) {
      tracking.push_back(Cells(l));
    } else {
      ++paper_rows;
      EXPECT_TRUE(l.find("turn_ramps") != std::string::npos || l.find("corridor_exit") != std::string::npos) << l;
    }
  }
  EXPECT_EQ(paper_rows, 2);
  // Per scenario: LiDAR only seed 1 and worst, with odometry seed 1 and worst.
  ASSERT_EQ(tracking.size(), 8u) << r.output;
  int worst = 0;
  for (const std::vector<std::string>& c : tracking) {
    ASSERT_EQ(c.size(), 10u);
    EXPECT_TRUE(c[1] == "no" || c[1] == "yes");
    worst += c[2] == "worst of 1,2";
    // corridor_exit has two blind stretches (out and back), turn_ramps none.
    const std::string episodes = c[8].substr(c[8].find('/', c[8].find('(')) + 1);
    EXPECT_EQ(episodes, c[0] == "corridor_exit" ? "2)" : "0)") << c[0] << ": " << c[8];
  }
  EXPECT_EQ(worst, 4);
}

TEST(BenchAccuracyCliTest, BadFlagsAreExit2) {
  EXPECT_EQ(RunReflo("bench-accuracy --only=nope").exit_code, 2);
  EXPECT_EQ(RunReflo("bench-accuracy --seeds=1,x").exit_code, 2);
  EXPECT_EQ(RunReflo("bench-accuracy --seeds=-3").exit_code, 2);
  EXPECT_EQ(RunReflo("bench-accuracy --seeds=,").exit_code, 2);
}

}  // namespace
