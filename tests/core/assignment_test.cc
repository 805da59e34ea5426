#include "reflo/core/assignment.h"

#include <algorithm>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

namespace reflo {
namespace {

// Exhaustive minimum over all injections rows -> cols.
double BruteForce(const std::vector<double>& c, int n, int m) {
  std::vector<int> cols(m);
  std::iota(cols.begin(), cols.end(), 0);
  double best = 1e300;
  do {
    double sum = 0;
    for (int r = 0; r < n; ++r) sum += c[r * m + cols[r]];
    best = std::min(best, sum);
  } while (std::next_permutation(cols.begin(), cols.end()));
  return best;
}

TEST(AssignmentTest, MatchesBruteForceOnRandomMatrices) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  Assignment a;
  std::vector<int> row_to_col;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + trial % 4, m = n + trial % 3;
    std::vector<double> c(n * m);
    for (double& v : c) v = u(rng);
    ASSERT_TRUE(a.Solve(c, n, m, &row_to_col));
    double sum = 0;
    std::vector<int> seen(m, 0);
    for (int r = 0; r < n; ++r) {
      ASSERT_GE(row_to_col[r], 0);
      EXPECT_EQ(seen[row_to_col[r]]++, 0) << "column used twice";
      sum += c[r * m + row_to_col[r]];
    }
    EXPECT_NEAR(sum, BruteForce(c, n, m), 1e-9);
  }
}

TEST(AssignmentTest, GreedyTrapIsSolvedOptimally) {
  // Greedy takes (0,0)=1 and is forced into (1,1)=100; optimal is 2+3.
  const std::vector<double> c = {1, 2, 3, 100};
  Assignment a;
  std::vector<int> r;
  ASSERT_TRUE(a.Solve(c, 2, 2, &r));
  EXPECT_EQ(r[0], 1);
  EXPECT_EQ(r[1], 0);
}

TEST(AssignmentTest, RejectsBadSizes) {
  Assignment a;
  std::vector<int> r;
  EXPECT_FALSE(a.Solve({1, 2}, 2, 1, &r));   // rows > cols
  EXPECT_FALSE(a.Solve({1}, 2, 2, &r));      // matrix too small
  EXPECT_TRUE(a.Solve({}, 0, 0, &r));
}

}  // namespace
}  // namespace reflo
