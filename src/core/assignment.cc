#include "reflo/core/assignment.h"

#include <cstddef>
#include <limits>

namespace reflo {

void Assignment::Reserve(int max_rows, int max_cols) {
  u_.reserve(max_rows + 1);
  v_.reserve(max_cols + 1);
  minv_.reserve(max_cols + 1);
  p_.reserve(max_cols + 1);
  way_.reserve(max_cols + 1);
  used_.reserve(max_cols + 1);
}

bool Assignment::Solve(const std::vector<double>& a, int n, int m, std::vector<int>* row_to_col) {
  if (n < 0 || m < 0 || n > m || a.size() < static_cast<std::size_t>(n) * m) return false;
  row_to_col->assign(n, -1);
  if (n == 0) return true;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // 1-based potentials as in the classic formulation; p_[j] = row matched to column j.
  u_.assign(n + 1, 0.0);
  v_.assign(m + 1, 0.0);
  p_.assign(m + 1, 0);
  way_.assign(m + 1, 0);
  for (int i = 1; i <= n; ++i) {
    p_[0] = i;
    int j0 = 0;
    minv_.assign(m + 1, kInf);
    used_.assign(m + 1, 0);
    do {
      used_[j0] = 1;
      const int i0 = p_[j0];
      double delta = kInf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (used_[j]) continue;
        const double cur = a[static_cast<std::size_t>(i0 - 1) * m + (j - 1)] - u_[i0] - v_[j];
        if (cur < minv_[j]) {
          minv_[j] = cur;
          way_[j] = j0;
        }
        if (minv_[j] < delta) {
          delta = minv_[j];
          j1 = j;
        }
      }
      if (j1 == 0) return false;  // only infinite costs left: caller must pad with finite dummies
      for (int j = 0; j <= m; ++j) {
        if (used_[j]) {
          u_[p_[j]] += delta;
          v_[j] -= delta;
        } else {
          minv_[j] -= delta;
        }
      }
      j0 = j1;
    } while (p_[j0] != 0);
    do {
      const int j1 = way_[j0];
      p_[j0] = p_[j1];
      j0 = j1;
    } while (j0);
  }
  for (int j = 1; j <= m; ++j) {
    if (p_[j] > 0) (*row_to_col)[p_[j] - 1] = j - 1;
  }
  return true;
}

}  // namespace reflo
