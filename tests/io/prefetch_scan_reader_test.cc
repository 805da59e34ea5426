// PrefetchScanReader hands out exactly the inner reader's scans and statuses,
// in order, whatever the ring's depth, and stops cleanly when dropped early.
#include "reflo/io/prefetch_scan_reader.h"

#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <new>
#include <string>
#include <utility>

namespace reflo {
namespace {

// Scans 0..n-1 (stamp = index, `beams` ranges of it), then `last` for ever.
class CountingReader : public ScanReader {
 public:
  CountingReader(int n, Status last, std::atomic<int>* reads, int beams = 100)
      : n_(n), last_(std::move(last)), reads_(reads), beams_(beams) {}
  Status Next(Scan* scan) override {
    ++*reads_;
    if (i_ >= n_) return last_;
    scan->stamp = i_;
    scan->ranges.assign(beams_, static_cast<double>(i_));
    scan->intensities.assign(beams_, 1.0);
    ++i_;
    return Status::Ok();
  }
  ScanFormat format() const override { return ScanFormat::kReflo; }
  std::string warning() const override { return i_ >= n_ ? "torn last line" : ""; }

 private:
  int n_, i_ = 0;
  Status last_;
  std::atomic<int>* reads_;
  int beams_;
};

TEST(PrefetchScanReaderTest, SameScansInOrderThenTheEndForEveryDepth) {
  for (int depth : {1, 2, 8, 64}) {
    std::atomic<int> reads{0};
    PrefetchScanReader reader(std::make_unique<CountingReader>(1000, Status::EndOfData(), &reads), depth);
    EXPECT_EQ(reader.format(), ScanFormat::kReflo);
    Scan scan;
    for (int i = 0; i < 1000; ++i) {
      ASSERT_TRUE(reader.Next(&scan).ok()) << depth << " " << i;
      ASSERT_EQ(scan.stamp, i);
      ASSERT_EQ(scan.ranges.size(), 100u);
      ASSERT_EQ(scan.ranges.front(), i);
    }
    EXPECT_EQ(reader.Next(&scan).code(), StatusCode::kEndOfData);
    EXPECT_EQ(reader.Next(&scan).code(), StatusCode::kEndOfData);  // and stays there
    EXPECT_EQ(reader.warning(), "torn last line");
    EXPECT_EQ(reads.load(), 1001);  // never read past the end
  }
}

TEST(PrefetchScanReaderTest, AnErrorComesAfterTheScansBeforeIt) {
  std::atomic<int> reads{0};
  PrefetchScanReader reader(
      std::make_unique<CountingReader>(5, Status::InvalidInput("scans.log:7: bad range"), &reads), 3);
  Scan scan;
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(reader.Next(&scan).ok());
  const Status s = reader.Next(&scan);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_EQ(s.message(), "scans.log:7: bad range");
  EXPECT_EQ(reader.Next(&scan).message(), "scans.log:7: bad range");
}

// Throws where a reader would run out of memory.
class ThrowingReader : public ScanReader {
 public:
  Status Next(Scan*) override { throw std::bad_alloc(); }
  ScanFormat format() const override { return ScanFormat::kReflo; }
};

TEST(PrefetchScanReaderTest, AnExceptionOnTheReaderThreadBecomesAStatus) {
  PrefetchScanReader reader(std::make_unique<ThrowingReader>(), 2);
  Scan scan;
  const Status s = reader.Next(&scan);
  EXPECT_EQ(s.code(), StatusCode::kInternal);
  EXPECT_NE(s.message().find("reading the scans: "), std::string::npos) << s.message();
}

TEST(PrefetchScanReaderTest, DroppedBeforeTheEndStopsItsThread) {
  std::atomic<int> reads{0};
  {
    PrefetchScanReader reader(std::make_unique<CountingReader>(1000000, Status::EndOfData(), &reads), 4);
    Scan scan;
    ASSERT_TRUE(reader.Next(&scan).ok());
  }  // the destructor must not wait for a million scans
  // At most the ring ahead of the one scan taken, plus the one in hand when it stopped.
  EXPECT_LE(reads.load(), 1 + 4 + 1);
}

}  // namespace
}  // namespace reflo
