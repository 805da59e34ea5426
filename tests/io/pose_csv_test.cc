#include "reflo/io/pose_csv.h"

#include <gtest/gtest.h>

#include "reflo/core/fail_reason.h"
#include "test_util.h"

namespace reflo {
namespace {

using testing::IsInputError;
using testing::ReadText;
using testing::TempDir;
using testing::WriteText;

// The contract's columns (section 6), without and with section 9's reason.
const std::string kHeader = "stamp,x,y,theta,status,rms,matched";
const std::string kHeaderWithReason = kHeader + ",reason";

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
  EXPECT_EQ(ReadText(path),
            kHeaderWithReason + "\n1700000000.049965,1.234567,-0.456789,0.0123456,2,0.004100,7,\n");
}

TEST(PoseCsv, ReasonIsTheLastColumnAfterTheExtras) {
  TempDir dir;
  const std::string path = dir.File("poses.csv");
  auto writer = PoseCsvWriter::Open(path, {"host_stamp"});
  ASSERT_TRUE(writer.ok());
  PoseRecord r = Record(1.0, 1.0, NavStatus::kMismatch);
  r.extra = {{"host_stamp", 12.5}};
  r.reason = FailReason::kNoAssociation;
  ASSERT_TRUE((*writer)->Write(r).ok());
  r = Record(2.0, 1.0, NavStatus::kExcellent);
  r.extra = {{"host_stamp", 13.5}};
  ASSERT_TRUE((*writer)->Write(r).ok());
  ASSERT_TRUE((*writer)->Close().ok());
  EXPECT_EQ(ReadText(path), kHeader + ",host_stamp,reason\n" +
                                "1.000000,1.000000,-0.456789,0.0123456,4,0.004100,7,12.5,no_association\n" +
                                "2.000000,1.000000,-0.456789,0.0123456,1,0.004100,7,13.5,\n");
}

TEST(PoseCsv, EveryReasonRoundTrips) {
  TempDir dir;
  const std::string path = dir.File("poses.csv");
  auto writer = PoseCsvWriter::Open(path, {"detected"});
  ASSERT_TRUE(writer.ok());
  std::vector<PoseRecord> rows;
  const NavStatus unlocalized[] = {NavStatus::kNotLocalized, NavStatus::kMismatch, NavStatus::kFailure};
  for (FailReason reason : kAllFailReasons) {
    for (NavStatus status : unlocalized) {
      PoseRecord r = Record(1.0 + 0.05 * rows.size(), 0.5, status);
      r.extra = {{"detected", 3.0}};
      r.reason = reason;
      rows.push_back(r);
    }
    // A localized row between them: its cell stays empty, and reads back kNone.
    PoseRecord good = Record(1.0 + 0.05 * rows.size(), 0.5, NavStatus::kGood);
    good.extra = {{"detected", 8.0}};
    rows.push_back(good);
  }
  for (const PoseRecord& r : rows) ASSERT_TRUE((*writer)->Write(r).ok());
  ASSERT_TRUE((*writer)->Close().ok());
  const auto back = ReadPoseCsv(path);
  ASSERT_TRUE(back.ok()) << back.status().message();
  ASSERT_EQ(back->size(), rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ((*back)[i].reason, rows[i].reason) << i << " " << ToString(rows[i].reason);
    EXPECT_EQ((*back)[i].status, rows[i].status) << i;
    ASSERT_EQ((*back)[i].extra.size(), 1u) << "reason must not land in the extras";
    EXPECT_EQ((*back)[i].extra[0].first, "detected");
  }
  // The file holds each word (kNone: an empty cell).
  const std::string text = ReadText(path);
  for (FailReason reason : kAllFailReasons) {
    if (reason == FailReason::kNone) continue;
    EXPECT_NE(text.find(std::string(",") + ToString(reason) + "\n"), std::string::npos) << ToString(reason);
  }
}

TEST(PoseCsv, FilesWithoutTheReasonColumnStillRead) {
  TempDir dir;
  // An older localize output, and a truth file: no reason column, reason kNone.
  const std::string old = WriteText(dir.File("old.csv"), kHeader + ",detected\n1.0,1,2,0.5,4,0.001,3,5\n");
  const auto rows = ReadPoseCsv(old);
  ASSERT_TRUE(rows.ok()) << rows.status().message();
  ASSERT_EQ(rows->size(), 1u);
  EXPECT_EQ((*rows)[0].reason, FailReason::kNone);
  ASSERT_EQ((*rows)[0].extra.size(), 1u);
  EXPECT_EQ((*rows)[0].extra[0].second, 5.0);
  // A status 0/4/5 row with an empty reason (e.g. decoded from old CAN logs) is accepted.
  const std::string empty =
      WriteText(dir.File("empty.csv"), kHeaderWithReason + "\n1.0,1,2,0.5,5,0.001,0,\n");
  const auto e = ReadPoseCsv(empty);
  ASSERT_TRUE(e.ok()) << e.status().message();
  EXPECT_EQ((*e)[0].reason, FailReason::kNone);
  // Spaces around the word, and CRLF, as for the numbers.
  const std::string spaced =
      WriteText(dir.File("spaced.csv"), kHeaderWithReason + " \r\n1.0,1,2,0.5,0,0.001,0, jump \r\n");
  const auto sp = ReadPoseCsv(spaced);
  ASSERT_TRUE(sp.ok()) << sp.status().message();
  EXPECT_EQ((*sp)[0].reason, FailReason::kJump);
}

TEST(PoseCsv, TruthWriterOmitsTheReasonColumn) {
  TempDir dir;
  const std::string path = dir.File("truth.csv");
  auto writer = PoseCsvWriter::Open(path, {}, PoseCsvWriter::ReasonColumn::kOmit);
  ASSERT_TRUE(writer.ok());
  ASSERT_TRUE((*writer)->Write(Record(1.0, 1.0, NavStatus::kExcellent)).ok());
  PoseRecord why = Record(2.0, 1.0, NavStatus::kMismatch);
  why.reason = FailReason::kRms;
  // The reason would be lost: refused, not dropped silently.
  EXPECT_EQ((*writer)->Write(why).code(), StatusCode::kInternal);
  ASSERT_TRUE((*writer)->Close().ok());
  EXPECT_EQ(ReadText(path), kHeader + "\n1.000000,1.000000,-0.456789,0.0123456,1,0.004100,7\n");
}

TEST(PoseCsv, WriterRefusesReasonsThatBreakTheFormat) {
  TempDir dir;
  auto writer = PoseCsvWriter::Open(dir.File("p.csv"));
  ASSERT_TRUE(writer.ok());
  PoseRecord r = Record(1.0, 1.0, NavStatus::kGood);
  r.reason = FailReason::kWeakGeometry;  // status 1-3 rows have no reason (section 9)
  EXPECT_EQ((*writer)->Write(r).code(), StatusCode::kInternal);
  r.status = NavStatus::kMismatch;
  r.reason = static_cast<FailReason>(kNumFailReasons);  // not a code
  EXPECT_EQ((*writer)->Write(r).code(), StatusCode::kInternal);
  r.reason = FailReason::kWeakGeometry;
  EXPECT_TRUE((*writer)->Write(r).ok());
  // An extra column of that name would read back as the reason.
  EXPECT_EQ(PoseCsvWriter::Open(dir.File("q.csv"), {"reason"}).status().code(), StatusCode::kInvalidInput);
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
      // The reason column (section 9): an unknown word, the wrong case, a number, a word on a
      // localized row, a missing cell, and the column anywhere but last.
      {kHeaderWithReason + "\n1.0,1,2,0.5,4,0.001,3,no_association\n2.0,1,2,0.5,4,0.001,3,no_assoc\n", 3},
      {kHeaderWithReason + "\n1.0,1,2,0.5,0,0.001,3,No_Detections\n", 2},
      {kHeaderWithReason + "\n1.0,1,2,0.5,5,0.001,3,3\n", 2},
      {kHeaderWithReason + "\n1.0,1,2,0.5,2,0.001,3,weak_geometry\n", 2},
      {kHeaderWithReason + "\n1.0,1,2,0.5,4,0.001,3\n", 2},
      {kHeader + ",reason,host_stamp\n1.0,1,2,0.5,4,0.001,3,rms,12.5\n", 1},
  };
  for (const Case& c : cases) {
    const std::string path = WriteText(dir.File("bad.csv"), c.text);
    EXPECT_TRUE(IsInputError(ReadPoseCsv(path).status(), path, c.line)) << c.text;
  }
  // The message says which word and which words would do.
  const std::string bad_word =
      WriteText(dir.File("word.csv"), kHeaderWithReason + "\n1.0,1,2,0.5,4,0.001,3,no_assoc\n");
  const std::string message = ReadPoseCsv(bad_word).status().message();
  EXPECT_NE(message.find("reason 'no_assoc' is not one of no_detections, few_detections"), std::string::npos)
      << message;
  EXPECT_NE(message.find("invalid_scan"), std::string::npos) << message;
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
