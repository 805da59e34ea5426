#include "reflo/core/matcher.h"

#include <gtest/gtest.h>

#include "synthetic_scan.h"

namespace reflo {
namespace {

std::vector<Eigen::Vector2d> SeenFrom(const ReflectorMap& map, const Pose2& T_map_lidar) {
  std::vector<Eigen::Vector2d> p;
  for (const Reflector& r : map.reflectors) p.push_back(T_map_lidar.inverse() * r.position);
  return p;
}

class MatcherTest : public ::testing::TestWithParam<AssociationMethod> {};

TEST_P(MatcherTest, AssociatesAtAnOffsetPrediction) {
  const ReflectorMap map = testing::HallMap();
  const MapIndex index(map, 2.0);
  MatchOptions o;
  o.method = GetParam();
  NavigationMatcher matcher(o, &index, 64);
  const Pose2 truth(7.0, 4.0, 0.6);
  const std::vector<Eigen::Vector2d> seen = SeenFrom(map, truth);
  std::vector<Match> matches;
  // Prediction 5 cm and 0.5 deg off.
  matcher.Associate(seen, Pose2(7.05, 3.97, 0.6 + 0.0087), 1.0, &matches);
  ASSERT_EQ(matches.size(), seen.size());
  for (const Match& m : matches) EXPECT_EQ(m.map_index, m.detection);
}

TEST_P(MatcherTest, OneToOne) {
  const ReflectorMap map = testing::MakeMap({{5, 0}, {0, 5}, {-5, 0}});
  const MapIndex index(map, 2.0);
  MatchOptions o;
  o.method = GetParam();
  NavigationMatcher matcher(o, &index, 16);
  // Two detections 2 cm either side of reflector 0.
  std::vector<Eigen::Vector2d> seen = {{5.0, 0.02}, {5.0, -0.025}, {0, 5}, {-5, 0}};
  std::vector<Match> matches;
  matcher.Associate(seen, Pose2(), 1.0, &matches);
  int to_zero = 0;
  for (const Match& m : matches) to_zero += m.map_index == 0;
  EXPECT_EQ(to_zero, 1);
  EXPECT_EQ(matches.size(), 3u);
}

TEST(MatcherGnnTest, DetectionsSharingReflectorsAreAssignedTogether) {
  // Two reflectors 0.1 m apart, both inside both detections' gates: taken
  // nearest-first, the second detection would lose A to the first and then
  // have to settle; assigned together (their own connected component), the
  // total cost is least with d0 -> A (3 cm) and d1 -> B (6 cm). A third,
  // lone detection is its own component.
  const ReflectorMap map = testing::MakeMap({{6.0, 0.0}, {6.1, 0.0}, {0.0, 7.0}});
  const MapIndex index(map, 2.0);
  MatchOptions o;
  o.method = AssociationMethod::kGatedNearestNeighbour;
  NavigationMatcher matcher(o, &index, 16);
  const std::vector<Eigen::Vector2d> seen = {{6.03, 0.0}, {6.04, 0.0}, {0.0, 7.01}};
  std::vector<Match> matches;
  matcher.Associate(seen, Pose2(), 1.0, &matches);
  ASSERT_EQ(matches.size(), 3u);
  int map_of[3] = {-1, -1, -1};
  for (const Match& m : matches) map_of[m.detection] = m.map_index;
  EXPECT_EQ(map_of[0], 0);
  EXPECT_EQ(map_of[1], 1);
  EXPECT_EQ(map_of[2], 2);
}

TEST_P(MatcherTest, FarOffDetectionsAndBadPosesMatchNothing) {
  const ReflectorMap map = testing::HallMap();
  const MapIndex index(map, 2.0);
  MatchOptions o;
  o.method = GetParam();
  NavigationMatcher matcher(o, &index, 64);
  std::vector<Match> matches;
  matcher.Associate(SeenFrom(map, Pose2(7, 4, 0.6)), Pose2(7, 4, 0.6 + 0.5), 1.0, &matches);
  EXPECT_LT(matches.size(), 3u);  // 29 deg off: nothing plausible
  matcher.Associate(SeenFrom(map, Pose2(7, 4, 0.6)), Pose2(NAN, 0, 0), 1.0, &matches);
  EXPECT_TRUE(matches.empty());
  // Inside d_near: ignored.
  matcher.Associate({{0.1, 0.0}}, Pose2(0.2, 0.4, 0), 1.0, &matches);
  EXPECT_TRUE(matches.empty());
}

INSTANTIATE_TEST_SUITE_P(Methods, MatcherTest,
                         ::testing::Values(AssociationMethod::kGatedNearestNeighbour, AssociationMethod::kPaperWeight));

}  // namespace
}  // namespace reflo
