// Minimum-cost one-to-one assignment (Hungarian / Kuhn-Munkres, O(n^2 m)) on
// a dense rows x cols matrix with rows <= cols. Buffers are kept between
// calls: no allocation once the largest size has been seen.
#ifndef REFLO_CORE_ASSIGNMENT_H_
#define REFLO_CORE_ASSIGNMENT_H_

#include <vector>

namespace reflo {

class Assignment {
 public:
  void Reserve(int max_rows, int max_cols);
  // cost(r, c) = costs[r * cols + c]. Fills (*row_to_col)[r] with the column of row r.
  // Returns false when rows > cols or a size is negative.
  bool Solve(const std::vector<double>& costs, int rows, int cols, std::vector<int>* row_to_col);

 private:
  std::vector<double> u_, v_, minv_;
  std::vector<int> p_, way_;
  std::vector<char> used_;
};

}  // namespace reflo

#endif  // REFLO_CORE_ASSIGNMENT_H_
