#include "reflo/io/prefetch_scan_reader.h"

#include <algorithm>
#include <exception>
#include <string>
#include <utility>

namespace reflo {

PrefetchScanReader::PrefetchScanReader(std::unique_ptr<ScanReader> inner, int depth)
    : inner_(std::move(inner)), format_(inner_->format()), ring_(static_cast<size_t>(std::max(1, depth))) {
  thread_ = std::thread([this] { Produce(); });
}

PrefetchScanReader::~PrefetchScanReader() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  freed_.notify_all();
  thread_.join();
}

void PrefetchScanReader::Produce() {
  size_t tail = 0;
  while (true) {
    {
      std::unique_lock<std::mutex> lock(mu_);
      freed_.wait(lock, [this] { return stop_ || count_ < ring_.size(); });
      if (stop_) return;
      tail = (head_ + count_) % ring_.size();
    }
    // The slot is the producer's alone until it is counted as filled.
    Slot& slot = ring_[tail];
    // An exception must not end the program on this thread; the caller gets it as a status.
    try {
      slot.status = inner_->Next(&slot.scan);
    } catch (const std::exception& e) {
      slot.status = Status::Internal(std::string("reading the scans: ") + e.what());
    }
    const bool last = !slot.status.ok();
    {
      std::lock_guard<std::mutex> lock(mu_);
      ++count_;
      finished_ = last;
    }
    filled_.notify_one();
    if (last) return;
  }
}

Status PrefetchScanReader::Next(Scan* scan) {
  std::unique_lock<std::mutex> lock(mu_);
  if (ended_) return final_;
  filled_.wait(lock, [this] { return count_ > 0; });
  Slot& slot = ring_[head_];
  if (!slot.status.ok()) {
    ended_ = true;
    final_ = slot.status;
    return final_;
  }
  std::swap(*scan, slot.scan);  // the slot keeps the caller's old buffers for the next read
  head_ = (head_ + 1) % ring_.size();
  --count_;
  lock.unlock();
  freed_.notify_one();
  return Status::Ok();
}

std::string PrefetchScanReader::warning() const {
  std::lock_guard<std::mutex> lock(mu_);
  // The producer stops after the inner reader's last status: it no longer touches inner_.
  return finished_ ? inner_->warning() : std::string();
}

}  // namespace reflo
