#include "reflo/io/odometry_csv.h"

#include <gtest/gtest.h>

#include "test_util.h"

namespace reflo {
namespace {

using testing::IsInputError;
using testing::TempDir;
using testing::WriteText;

TEST(OdometryCsv, RoundTrip) {
  TempDir dir;
  const std::string path = dir.File("odom.csv");
  std::vector<OdomSample> samples;
  for (int i = 0; i < 100; ++i)
    samples.push_back({1700000000.01 * 1.0 + 0.01 * i, 1.2034 + 1e-5 * i, 0.0512 - 0.001 * i});
  ASSERT_TRUE(WriteOdometry(path, samples).ok());
  EXPECT_EQ(testing::ReadText(path).rfind("stamp,v,omega\n1700000000.010000,1.2034,0.0512\n", 0), 0u);
  const auto back = ReadOdometry(path);
  ASSERT_TRUE(back.ok()) << back.status().message();
  ASSERT_EQ(back->size(), samples.size());
  for (size_t i = 0; i < samples.size(); ++i) {
    EXPECT_NEAR((*back)[i].stamp, samples[i].stamp, 5e-7);
    // %.9g: relative error below 5e-9.
    EXPECT_NEAR((*back)[i].v, samples[i].v, 1e-8);
    EXPECT_NEAR((*back)[i].omega, samples[i].omega, 1e-8);
  }
}

TEST(OdometryCsv, MalformedNamesFileAndLine) {
  TempDir dir;
  const std::string h = "stamp,v,omega\n", good = "1.0,1.2,0.05\n";
  struct Case {
    std::string text;
    long line;
  };
  const Case cases[] = {
      {"stamp,v\n" + good, 1},           {"stamp,speed,omega\n" + good, 1},
      {h + good + "2.0,1.2\n", 3},       {h + good + "2.0,1.2,0.05,1\n", 3},
      {h + good + "2.0,fast,0.05\n", 3}, {h + good + "2.0,1.2,0.05x\n", 3},
      {h + good + "2.0,nan,0.05\n", 3},  {h + good + "2.0,1.2,inf\n", 3},
      {h + good + "0.5,1.2,0.05\n", 3},
  };
  for (const Case& c : cases) {
    const std::string path = WriteText(dir.File("bad.csv"), c.text);
    EXPECT_TRUE(IsInputError(ReadOdometry(path).status(), path, c.line)) << c.text;
  }
  EXPECT_EQ(ReadOdometry(dir.File("missing.csv")).status().code(), StatusCode::kNotFound);
  const std::string empty = WriteText(dir.File("empty.csv"), "");
  EXPECT_TRUE(IsInputError(ReadOdometry(empty).status(), empty, 0));
  EXPECT_TRUE(IsInputError(ReadOdometry(dir.path()).status(), dir.path(), 0));
  // The writer refuses what the reader would refuse, and leaves no file.
  EXPECT_EQ(WriteOdometry(dir.File("w.csv"), {{2.0, 1, 0}, {1.0, 1, 0}}).code(), StatusCode::kInvalidInput);
  EXPECT_FALSE(testing::Exists(dir.File("w.csv")));
}

}  // namespace
}  // namespace reflo
