// The framing check in front of rosbag_storage (src/rosbag/bag_framing.h): a
// well-formed bag passes, and each kind of damage that made rosbag_storage
// read out of bounds (tests/fuzz/fuzz_bag.cc) is refused with its byte.
#include "../../src/rosbag/bag_framing.h"

#include "../../src/rosbag/bag_common.h"

#include <unistd.h>

#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/LaserScan.h>

#include "reflo/rosbag/bag_input.h"

namespace reflo::rosbag_input::internal {
namespace {

// Written by rosbag_storage: three LaserScans and three Odometry messages in one uncompressed chunk.
const std::string kPlain = std::string(REFLO_SOURCE_DIR) + "/tests/fuzz/corpus/bag/plain.bag";
const std::string kLz4 = std::string(REFLO_SOURCE_DIR) + "/tests/fuzz/corpus/bag/lz4_two_topics.bag";

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

uint32_t Get32(const std::string& b, size_t at) {
  return static_cast<uint8_t>(b[at]) | static_cast<uint8_t>(b[at + 1]) << 8 | static_cast<uint8_t>(b[at + 2]) << 16 |
         static_cast<uint32_t>(static_cast<uint8_t>(b[at + 3])) << 24;
}
void Put32(std::string* b, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) (*b)[at + i] = static_cast<char>(v >> (8 * i));
}

// The offset of the value of header field `name` in the record at `record`.
size_t FieldValue(const std::string& b, size_t record, const std::string& name) {
  const uint32_t header_len = Get32(b, record);
  for (size_t at = record + 4; at < record + 4 + header_len;) {
    const uint32_t len = Get32(b, at);
    if (b.compare(at + 4, name.size() + 1, name + "=") == 0) return at + 4 + name.size() + 1;
    at += 4 + len;
  }
  ADD_FAILURE() << "no field " << name;
  return 0;
}

// The first byte of the data of the record at `record` (after its header and data length).
size_t DataOf(const std::string& b, size_t record) { return record + 4 + Get32(b, record) + 4; }

// The first top-level record whose op is `op`.
size_t FindRecord(const std::string& b, char op) {
  for (size_t at = 13; at + 8 <= b.size();) {
    const size_t data = at + 4 + Get32(b, at);
    if (b[FieldValue(b, at, "op")] == op) return at;
    at = data + 4 + Get32(b, data);
  }
  ADD_FAILURE() << "no record of op " << static_cast<int>(op);
  return 0;
}

class BagFramingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    bag_ = Slurp(kPlain);
    ASSERT_GT(bag_.size(), 1000u) << kPlain;
    path_ = ::testing::TempDir() + "reflo_framing_" + std::to_string(getpid()) + ".bag";
  }
  void TearDown() override { std::remove(path_.c_str()); }
  Status Check(const std::string& bytes) {
    std::ofstream(path_, std::ios::binary) << bytes;
    return CheckBagFraming(path_);
  }
  static constexpr size_t kFileHeader = 13;  // after "#ROSBAG V2.0\n"
  std::string bag_, path_;
};

TEST_F(BagFramingTest, BagsWrittenByRosbagStoragePass) {
  EXPECT_TRUE(CheckBagFraming(kPlain).ok()) << CheckBagFraming(kPlain).message();
  EXPECT_TRUE(CheckBagFraming(kLz4).ok()) << CheckBagFraming(kLz4).message();
  EXPECT_EQ(CheckBagFraming("/nonexistent.bag").code(), StatusCode::kNotFound);
}

TEST_F(BagFramingTest, AFieldLongerThanItsHeaderIsRefused) {
  std::string b = bag_;
  Put32(&b, kFileHeader + 4, Get32(b, kFileHeader) + 100);  // the first field of the file header
  const Status s = Check(b);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(s.message().find("byte 17: header field of"), std::string::npos) << s.message();
}

TEST_F(BagFramingTest, ARecordPastTheEndIsRefused) {
  std::string b = bag_;
  Put32(&b, kFileHeader, 0x7fffffff);
  EXPECT_NE(Check(b).message().find("byte 13: record header of 2147483647 bytes does not fit"), std::string::npos);
  EXPECT_EQ(Check(bag_.substr(0, bag_.size() - 3)).code(), StatusCode::kInvalidInput);  // cut off
}

TEST_F(BagFramingTest, AnIndexPositionInsideARecordIsRefused) {
  std::string b = bag_;
  const size_t at = FieldValue(b, kFileHeader, "index_pos");
  Put32(&b, at, Get32(b, at) + 1);
  const Status s = Check(b);
  EXPECT_NE(s.message().find("where no record starts"), std::string::npos) << s.message();
}

TEST_F(BagFramingTest, MoreConnectionsCountedThanTheIndexHoldsIsRefused) {
  std::string b = bag_;
  const size_t at = FieldValue(b, kFileHeader, "conn_count");
  Put32(&b, at, Get32(b, at) + 1);
  const Status s = Check(b);
  EXPECT_NE(s.message().find("fewer connections or chunks"), std::string::npos) << s.message();
}

TEST_F(BagFramingTest, AMessageOffsetInsideARecordIsRefused) {
  std::string b = bag_;
  const size_t index = FindRecord(b, 0x04);  // index data: (time, offset) per message of the chunk before it
  const size_t data = DataOf(b, index);
  Put32(&b, data + 8, Get32(b, data + 8) + 2);
  const Status s = Check(b);
  EXPECT_NE(s.message().find("is not a message of its chunk"), std::string::npos) << s.message();
}

// A record, but a connection: rosbag_storage would read its data as the next record.
TEST_F(BagFramingTest, AMessageOffsetAtAConnectionRecordIsRefused) {
  std::string b = bag_;
  const size_t index = FindRecord(b, 0x04);
  const size_t data = DataOf(b, index);
  ASSERT_GT(Get32(b, data + 8), 0u);  // the chunk begins with the topic's connection record
  Put32(&b, data + 8, 0);
  const Status s = Check(b);
  EXPECT_NE(s.message().find("message offset 0 is not a message of its chunk"), std::string::npos) << s.message();
}

// rosbag_storage seeks to a chunk info's chunk_pos; only the file header's
// index_pos may be 0 (an unindexed bag). fuzz_bag: chunk_pos 0, a 2.3 GB header length.
TEST_F(BagFramingTest, AChunkPositionOfZeroIsRefused) {
  std::string b = bag_;
  const size_t info = FindRecord(b, 0x06);
  const size_t at = FieldValue(b, info, "chunk_pos");
  Put32(&b, at, 0);
  Put32(&b, at + 4, 0);
  const Status s = Check(b);
  EXPECT_NE(s.message().find("byte " + std::to_string(info) + ": points to byte 0, where no record starts"),
            std::string::npos)
      << s.message();
}

// rosbag_storage reads `count` entries and then the next record from there:
// the fuzzer's bag had an index record of count 0 and 36 bytes of data, so the
// next header length came from the entries (a 2.3 GB allocation).
TEST_F(BagFramingTest, IndexDataLongerThanItsCountIsRefused) {
  std::string b = bag_;
  const size_t index = FindRecord(b, 0x04);
  ASSERT_EQ(Get32(b, FieldValue(b, index, "count")), 3u);  // three messages per topic
  Put32(&b, FieldValue(b, index, "count"), 0);
  const Status s = Check(b);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(s.message().find("byte " + std::to_string(index) +
                             ": index data of 36 bytes is not its count (0) of 12-byte entries"),
            std::string::npos)
      << s.message();
  EXPECT_FALSE(OpenBagScans(path_, "").ok());
}

TEST_F(BagFramingTest, AChunkInfoThatIsNotItsCountIsRefused) {
  const size_t info = FindRecord(bag_, 0x06);
  ASSERT_EQ(Get32(bag_, FieldValue(bag_, info, "count")), 2u);  // LaserScan and Odometry
  for (uint32_t count : {1u, 3u}) {
    std::string b = bag_;
    Put32(&b, FieldValue(b, info, "count"), count);
    const Status s = Check(b);
    EXPECT_NE(s.message().find("byte " + std::to_string(info) + ": chunk info of 16 bytes is not its count (" +
                               std::to_string(count) + ")"),
              std::string::npos)
        << s.message();
  }
}

TEST_F(BagFramingTest, ACompressedChunkIsCheckedInside) {
  std::string b = Slurp(kLz4);
  const size_t chunk = FindRecord(b, 0x05);
  const size_t data = DataOf(b, chunk);
  b[data + Get32(b, data - 4) / 2] ^= 0x5a;  // damage in the compressed stream
  const Status s = Check(b);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(s.message().find("byte " + std::to_string(data)), std::string::npos) << s.message();
}

TEST_F(BagFramingTest, OtherFirstLinesAreRefused) {
  EXPECT_NE(Check("#ROSBAG V1.2\n" + bag_.substr(13)).message().find("#ROSBAG V2.0"), std::string::npos);
  EXPECT_EQ(Check("").code(), StatusCode::kInvalidInput);
}

// Through the adapter: the damage is exit-2 material naming the file.
TEST_F(BagFramingTest, TheAdapterReportsTheDamageWithTheFileName) {
  std::string b = bag_;
  Put32(&b, kFileHeader + 4, 0xffffff00u);
  std::ofstream(path_, std::ios::binary) << b;
  auto reader = OpenBagScans(path_, "");
  ASSERT_FALSE(reader.ok());
  EXPECT_EQ(reader.status().code(), StatusCode::kInvalidInput);
  EXPECT_EQ(reader.status().message().rfind(path_ + ": not a readable ROS bag (byte 17", 0), 0u)
      << reader.status().message();
  EXPECT_FALSE(ReadBagOdometry(path_, "").ok());
}

template <typename T>
std::vector<uint8_t> Serialize(const T& msg) {
  std::vector<uint8_t> bytes(ros::serialization::serializationLength(msg));
  ros::serialization::OStream out(bytes.data(), static_cast<uint32_t>(bytes.size()));
  ros::serialization::serialize(out, msg);
  return bytes;
}

// Message lengths: checked before roscpp_serialization resizes to them.
TEST(MessageLengthsTest, ALaserScanFitsUntilALengthRunsPastItsBytes) {
  sensor_msgs::LaserScan m;
  m.header.frame_id = "laser";
  m.ranges.assign(10, 1.0f);
  m.intensities.assign(10, 100.0f);
  std::vector<uint8_t> b = Serialize(m);
  EXPECT_TRUE(LaserScanLengthsFit(b.data(), b.size()));
  EXPECT_FALSE(LaserScanLengthsFit(b.data(), b.size() - 1));  // one byte short
  // The ranges' count follows header (4 + 8 + 4 + 5 bytes) and 7 floats: make it 4e9.
  const size_t ranges = 4 + 8 + 4 + 5 + 7 * 4;
  ASSERT_EQ(b[ranges], 10);
  b[ranges + 3] = 0xee;
  EXPECT_FALSE(LaserScanLengthsFit(b.data(), b.size()));
  b = Serialize(m);
  b[12] = 0xff;  // the frame_id's length
  EXPECT_FALSE(LaserScanLengthsFit(b.data(), b.size()));
}

TEST(MessageLengthsTest, AnOdometryFitsUntilItsChildFrameRunsPast) {
  nav_msgs::Odometry o;
  o.header.frame_id = "odom";
  o.child_frame_id = "base_link";
  std::vector<uint8_t> b = Serialize(o);
  EXPECT_TRUE(OdometryLengthsFit(b.data(), b.size()));
  EXPECT_FALSE(OdometryLengthsFit(b.data(), b.size() - 8));
  const size_t child = 4 + 8 + 4 + 4;
  ASSERT_EQ(b[child], 9);
  b[child + 2] = 0x40;
  EXPECT_FALSE(OdometryLengthsFit(b.data(), b.size()));
}

}  // namespace
}  // namespace reflo::rosbag_input::internal
