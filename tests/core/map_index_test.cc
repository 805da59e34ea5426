#include "reflo/core/map_index.h"

#include <algorithm>
#include <random>

#include <gtest/gtest.h>

namespace reflo {
namespace {

ReflectorMap RandomMap(int n, double size, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-size, size);
  ReflectorMap map;
  for (int i = 0; i < n; ++i) {
    Reflector r;
    r.id = i + 1;
    r.position = {u(rng), u(rng)};
    map.reflectors.push_back(r);
  }
  return map;
}

TEST(MapIndexTest, RadiusQueryEqualsBruteForce) {
  const ReflectorMap map = RandomMap(500, 50.0, 3);
  const MapIndex index(map, 2.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-60.0, 60.0), ur(0.0, 8.0);
  std::vector<int> got;
  for (int q = 0; q < 200; ++q) {
    const Eigen::Vector2d p(u(rng), u(rng));
    const double radius = ur(rng);
    got.clear();
    index.QueryRadius(p, radius, &got);
    std::vector<int> want;
    int nearest = -1;
    double best = radius;
    for (int i = 0; i < index.size(); ++i) {
      const double d = (map.reflectors[i].position - p).norm();
      if (d <= radius) want.push_back(i);
      if (d <= best) {
        best = d;
        nearest = i;
      }
    }
    std::sort(got.begin(), got.end());
    EXPECT_EQ(got, want);
    EXPECT_EQ(index.Nearest(p, radius), nearest);
  }
}

TEST(MapIndexTest, DegenerateQueriesAreSafe) {
  const ReflectorMap map = RandomMap(10, 5.0, 1);
  const MapIndex index(map, 1.0);
  std::vector<int> out;
  index.QueryRadius({1e300, -1e300}, 5.0, &out);
  index.QueryRadius({NAN, 0.0}, 5.0, &out);
  index.QueryRadius({0.0, 0.0}, -1.0, &out);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(index.Nearest({1e300, 0.0}, 1e3), -1);
  const MapIndex empty(ReflectorMap{}, 1.0);
  EXPECT_EQ(empty.Nearest({0, 0}, 100.0), -1);
  // A huge map extent with a tiny cell must not allocate an absurd grid.
  ReflectorMap wide = RandomMap(3, 1.0, 2);
  wide.reflectors[0].position = {-1e6, -1e6};
  wide.reflectors[1].position = {1e6, 1e6};
  const MapIndex coarse(wide, 0.01);
  EXPECT_EQ(coarse.Nearest({1e6, 1e6}, 1.0), 1);
}

}  // namespace
}  // namespace reflo
