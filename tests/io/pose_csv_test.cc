#include "reflo/io/pose_csv.h"

#include <gtest/gtest.h>

#include "test_util.h"

namespace reflo {
namespace {

using testing::IsInputError;
using testing::ReadText;
using testing::TempDir;
using testing::WriteText;

const std::string kHeader = "stamp,x,y,theta,status,rms,matched";

PoseRecord Record(double stamp, double x, NavStatus status) {
  PoseRecord r;
  r.stamp = stamp;
  r.T_map_vehicle = Pose2(x, -0.456789, 0.0123456);
  r.status = status;
  r.rms = 0.0041;
  r.matched = 7;
  return r;
}

TEST(PoseCsv, WriterMatchesTheContractFormat) {
  TempDir dir;
  const std::string path = dir.File("poses.csv");
  auto writer = PoseCsvWriter::Open(path);
  ASSERT_TRUE(writer.ok());
  ASSERT_TRUE((*writer)->Write(Record(1700000000.049965, 1.234567, NavStatus::kGood)).ok());
  ASSERT_TRUE((*writer)->Flush().ok());
  EXPECT_FALSE(testing::Exists(path)) << "atomic: nothing before Close()";
  ASSERT_TRUE((*writer)->Close().ok());
  EXPECT_EQ(ReadText(path), kHeader + "\n1700000000.049965,1.234567,-0.456789,0.0123456,2,0.004100,7\n");
}

TEST(PoseCsv, RoundTripWithExtraColumns) {
  TempDir dir;
  const std::string path = dir.File("poses.csv");
  auto writer = PoseCsvWriter::Open(path, {"host_stamp", "cov_xx"});
  ASSERT_TRUE(writer.ok());
  std::vector<PoseRecord> rows;
  for (int i = 0; i < 6; ++i) {
    PoseRecord r = Record(1700000000.0 + 0.05 * i, 0.1 * i, static_cast<NavStatus>(i));
    r.extra = {{"host_stamp", 1765650000.123456 + i}, {"cov_xx", 1.25e-7 * (i + 1)}};
    rows.push_back(r);
    ASSERT_TRUE((*writer)->Write(r).ok());
  }
  PoseRecord wrong = rows[0];
  wrong.extra.pop_back();
  EXPECT_FALSE((*writer)->Write(wrong).ok());
  ASSERT_TRUE((*writer)->Close().ok());
  const auto back = ReadPoseCsv(path);
  ASSERT_TRUE(back.ok()) << back.status().message();
  ASSERT_EQ(back->size(), rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_NEAR((*back)[i].stamp, rows[i].stamp, 5e-7);
    EXPECT_NEAR((*back)[i].T_map_vehicle.x, rows[i].T_map_vehicle.x, 5e-7);
    EXPECT_NEAR((*back)[i].T_map_vehicle.theta, rows[i].T_map_vehicle.theta, 5e-8);
    EXPECT_EQ((*back)[i].status, rows[i].status);
    EXPECT_EQ((*back)[i].matched, 7);
    ASSERT_EQ((*back)[i].extra.size(), 2u);
    EXPECT_EQ((*back)[i].extra[0].first, "host_stamp");
    EXPECT_EQ((*back)[i].extra[0].second, rows[i].extra[0].second);  // extras are exact
    EXPECT_EQ((*back)[i].extra[1].second, rows[i].extra[1].second);
  }
}

TEST(PoseCsv, HeaderOnlyIsEmptyAndCrlfIsAccepted) {
  TempDir dir;
  const std::string a = WriteText(dir.File("a.csv"), kHeader + "\n");
  ASSERT_TRUE(ReadPoseCsv(a).ok());
  EXPECT_TRUE(ReadPoseCsv(a)->empty());
  const std::string b = WriteText(dir.File("b.csv"), kHeader + "\r\n1.0,1,2,0.5,1,nan,3\r\n");
  const auto rows = ReadPoseCsv(b);
  ASSERT_TRUE(rows.ok()) << rows.status().message();
  EXPECT_EQ(rows->size(), 1u);
}

TEST(PoseCsv, MalformedNamesFileAndLine) {
  TempDir dir;
  const std::string good = "1.0,1,2,0.5,1,0.001,3\n";
  struct Case {
    std::string text;
    long line;
  };
  const Case cases[] = {
      {"stamp,x,y,theta,status,rms\n" + good, 1},
      {"time,x,y,theta,status,rms,matched\n" + good, 1},
      {kHeader + ",\n" + good, 1},
      {kHeader + "\n" + good + "2.0,1,2,0.5,1,0.001\n", 3},
      {kHeader + "\n" + good + "2.0,1,2,0.5,1,0.001,3,9\n", 3},
      {kHeader + "\n" + good + "2.0,1,2x,0.5,1,0.001,3\n", 3},
      {kHeader + "\n" + good + "2.0,nan,2,0.5,1,0.001,3\n", 3},
      {kHeader + "\n" + good + "2.0,1,2,inf,1,0.001,3\n", 3},
      {kHeader + "\n" + good + "2.0,1,2,0.5,6,0.001,3\n", 3},
      {kHeader + "\n" + good + "2.0,1,2,0.5,-1,0.001,3\n", 3},
      {kHeader + "\n" + good + "2.0,1,2,0.5,1.5,0.001,3\n", 3},
      {kHeader + "\n" + good + "2.0,1,2,0.5,1,-0.001,3\n", 3},
      {kHeader + "\n" + good + "2.0,1,2,0.5,1,0.001,-3\n", 3},
      {kHeader + "\n" + good + "0.5,1,2,0.5,1,0.001,3\n", 3},
      {kHeader + ",host_stamp\n1.0,1,2,0.5,1,0.001,3,12.5\n2.0,1,2,0.5,1,0.001,3,abc\n", 3},
  };
  for (const Case& c : cases) {
    const std::string path = WriteText(dir.File("bad.csv"), c.text);
    EXPECT_TRUE(IsInputError(ReadPoseCsv(path).status(), path, c.line)) << c.text;
  }
  EXPECT_EQ(ReadPoseCsv(dir.File("missing.csv")).status().code(), StatusCode::kNotFound);
  const std::string empty = WriteText(dir.File("empty.csv"), "");
  EXPECT_TRUE(IsInputError(ReadPoseCsv(empty).status(), empty, 0));
  EXPECT_TRUE(IsInputError(ReadPoseCsv(dir.path()).status(), dir.path(), 0));
}

TEST(PoseCsv, AbandonedWriterLeavesNoFile) {
  TempDir dir;
  {
    auto writer = PoseCsvWriter::Open(dir.File("p.csv"));
    ASSERT_TRUE(writer.ok());
    ASSERT_TRUE((*writer)->Write(Record(1.0, 0.0, NavStatus::kGood)).ok());
  }
  EXPECT_TRUE(dir.Files().empty());
  EXPECT_EQ(PoseCsvWriter::Open(dir.File("p.csv"), {"a,b"}).status().code(), StatusCode::kInvalidInput);
}

}  // namespace
}  // namespace reflo
