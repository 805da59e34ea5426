// Recoverable errors, returned rather than thrown (Ceres / Abseil style).
// CHECK-style aborts are kept for programmer errors only.
#ifndef REFLO_COMMON_STATUS_H_
#define REFLO_COMMON_STATUS_H_

#include <optional>
#include <string>
#include <utility>

namespace reflo {

enum class StatusCode {
  kOk = 0,
  kInvalidInput,   // malformed file, bad flag value, inconsistent data (exit 2)
  kNotFound,       // missing file, unknown interface, unknown scenario (exit 2)
  kIoError,        // a read/write/socket failure that is not the input's fault (exit 1)
  kUnavailable,    // a device or peer is not reachable right now (exit 2 at start-up)
  kEndOfData,      // a reader has no more records (not an error)
  kInternal,       // anything else (exit 1)
};

class Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return Status(); }
  static Status InvalidInput(std::string m) { return Status(StatusCode::kInvalidInput, std::move(m)); }
  static Status NotFound(std::string m) { return Status(StatusCode::kNotFound, std::move(m)); }
  static Status IoError(std::string m) { return Status(StatusCode::kIoError, std::move(m)); }
  static Status Unavailable(std::string m) { return Status(StatusCode::kUnavailable, std::move(m)); }
  static Status EndOfData() { return Status(StatusCode::kEndOfData, "end of data"); }
  static Status Internal(std::string m) { return Status(StatusCode::kInternal, std::move(m)); }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }

  // Process exit status of interfaces.md section 1: 2 for bad usage or bad input, 1 otherwise.
  int ExitCode() const {
    switch (code_) {
      case StatusCode::kOk:
      case StatusCode::kEndOfData:
        return 0;
      case StatusCode::kInvalidInput:
      case StatusCode::kNotFound:
      case StatusCode::kUnavailable:
        return 2;
      default:
        return 1;
    }
  }

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

// A value or the Status explaining why there is none.
template <typename T>
class StatusOr {
 public:
  StatusOr(T value) : value_(std::move(value)) {}  // NOLINT: implicit by design
  StatusOr(Status status) : status_(std::move(status)) {}  // NOLINT
  bool ok() const { return value_.has_value(); }
  const Status& status() const { return status_; }
  T& value() & { return *value_; }
  const T& value() const& { return *value_; }
  T&& value() && { return std::move(*value_); }
  T* operator->() { return &*value_; }
  const T* operator->() const { return &*value_; }
  T& operator*() { return *value_; }
  const T& operator*() const { return *value_; }

 private:
  Status status_;
  std::optional<T> value_;
};

// "FILE:LINE: what" - the one-line form of interfaces.md section 1.
inline std::string Where(const std::string& file, long line = 0) {
  return line > 0 ? file + ":" + std::to_string(line) : file;
}

}  // namespace reflo

#endif  // REFLO_COMMON_STATUS_H_
