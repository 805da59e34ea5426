// Landmark pairs the batch solve put on one reflector are merged once, by
// their information; an anchor keeps its coordinates; distinct ones stay.
#include <gtest/gtest.h>

#include <vector>

#include "reflo/survey/survey.h"

namespace reflo::survey {
namespace {

SurveyedReflector At(int landmark, double x, double y, double sigma, int observations) {
  SurveyedReflector r;
  r.landmark = landmark;
  r.position = Eigen::Vector2d(x, y);
  r.has_sigma = sigma > 0.0;
  r.covariance = Eigen::Matrix2d::Identity() * sigma * sigma;
  r.observations = observations;
  return r;
}

TEST(SurveyMergeTest, APairOnOneReflectorBecomesOneWeighedByItsInformation) {
  // survey_warehouse seed 1: pairs 4-28 mm apart; a neighbour on the rack 3.5 m away stays.
  std::vector<SurveyedReflector> r = {At(1, 10.0, 5.0, 0.001, 40), At(2, 13.5, 5.0, 0.001, 40),
                                      At(3, 10.02, 5.0, 0.002, 10)};
  const std::vector<int> merged = MergeCoincident(0.15, &r);
  ASSERT_EQ(merged, std::vector<int>{3});
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].landmark, 1);
  // Information 1e6 and 0.25e6 per axis: the mean lies a fifth of the way.
  EXPECT_NEAR(r[0].position.x(), 10.004, 1e-9);
  EXPECT_NEAR(r[0].covariance(0, 0), 0.8e-6, 1e-12);
  EXPECT_EQ(r[0].observations, 50);
  EXPECT_EQ(r[1].landmark, 2);
  EXPECT_EQ(r[1].position.x(), 13.5);
}

TEST(SurveyMergeTest, AnAnchorKeepsItsCoordinatesAndChainsMergeIntoOne) {
  std::vector<SurveyedReflector> r = {At(1, 0.0, 0.0, 0.001, 5), At(2, 0.05, 0.0, 0.001, 5),
                                      At(3, 0.1, 0.0, 0.0, 5)};
  r[1].anchor = true;
  const std::vector<int> merged = MergeCoincident(0.15, &r);
  EXPECT_EQ(merged.size(), 2u);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_TRUE(r[0].anchor);
  EXPECT_EQ(r[0].position, Eigen::Vector2d(0.05, 0.0));
  EXPECT_EQ(r[0].observations, 15);
}

TEST(SurveyMergeTest, NothingWithinTheDistanceIsUntouched) {
  std::vector<SurveyedReflector> r = {At(1, 0.0, 0.0, 0.001, 5), At(2, 0.16, 0.0, 0.001, 5)};
  EXPECT_TRUE(MergeCoincident(0.15, &r).empty());
  EXPECT_EQ(r.size(), 2u);
}

}  // namespace
}  // namespace reflo::survey
