// A survey's warnings: refine's count of unmapped reflectors (with its advice
// to use --add_new, which survey has not) comes out in a survey's words.
#include <gtest/gtest.h>

#include <string>

#include "reflo/refine/refiner.h"
#include "reflo/survey/survey.h"

namespace reflo::survey {
namespace {

TEST(SurveyWarningsTest, UnmappedReflectorsAreWordedForASurvey) {
  refine::RefineResult refined;
  refined.new_reflectors.resize(82);
  refined.warnings = {"1 reflector(s) were seen fewer than 5 times or are poorly determined",
                      std::string("82") + refine::kUnmappedReflectorsWarning + " (not added; use --add_new)"};
  const std::vector<std::string> w = SurveyWarnings(refined);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[0], refined.warnings[0]);
  EXPECT_EQ(w[1].rfind("82 bright object(s) in the logs are not in the map", 0), 0u) << w[1];
  for (const std::string& s : w) EXPECT_EQ(s.find("--add_new"), std::string::npos) << s;
}

TEST(SurveyWarningsTest, NothingUnmappedAddsNothing) {
  refine::RefineResult refined;
  refined.warnings = {"mount y held at its prior"};
  EXPECT_EQ(SurveyWarnings(refined), refined.warnings);
}

}  // namespace
}  // namespace reflo::survey
