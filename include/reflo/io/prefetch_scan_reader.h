// A ScanReader that reads ahead on its own thread: parsing a text log then
// overlaps with the localizer, and a replay runs at the pace of the slower of
// the two instead of their sum (issue 14, section 6: reading was 40-50 us of
// a 100-120 us replay step). Scans are handed over by swapping buffers, so
// once the ring's scans have their size nothing is allocated.
#ifndef REFLO_IO_PREFETCH_SCAN_READER_H_
#define REFLO_IO_PREFETCH_SCAN_READER_H_

#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "reflo/io/scan_log.h"

namespace reflo {

class PrefetchScanReader : public ScanReader {
 public:
  // Starts reading `inner` at once, up to `depth` (>= 1) scans ahead.
  explicit PrefetchScanReader(std::unique_ptr<ScanReader> inner, int depth = 8);
  ~PrefetchScanReader() override;
  PrefetchScanReader(const PrefetchScanReader&) = delete;
  PrefetchScanReader& operator=(const PrefetchScanReader&) = delete;

  // The inner reader's scans and statuses in its order; its first non-Ok
  // status (EndOfData or an error) is returned from then on.
  Status Next(Scan* scan) override;
  ScanFormat format() const override { return format_; }
  // The inner reader's warning, once Next() has returned EndOfData.
  std::string warning() const override;

 private:
  struct Slot {
    Scan scan;
    Status status;
  };
  void Produce();

  std::unique_ptr<ScanReader> inner_;
  const ScanFormat format_;
  std::vector<Slot> ring_;
  size_t head_ = 0;   // next slot to hand out
  size_t count_ = 0;  // filled slots from head_
  bool stop_ = false;
  bool finished_ = false;  // the producer read its last (non-Ok) status
  Status final_ = Status::Ok();
  bool ended_ = false;     // Next() has returned final_
  mutable std::mutex mu_;
  std::condition_variable filled_, freed_;
  std::thread thread_;
};

}  // namespace reflo

#endif  // REFLO_IO_PREFETCH_SCAN_READER_H_
