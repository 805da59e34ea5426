#include "reflo/can/candump.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "reflo/can/quantize.h"
#include "reflo/io/atomic_file.h"

namespace reflo::can {
namespace {

constexpr char kHex[] = "0123456789ABCDEF";

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

// Splits off the next whitespace-separated token.
std::string_view NextToken(std::string_view* rest) {
  size_t i = 0;
  while (i < rest->size() && IsSpace((*rest)[i])) ++i;
  size_t j = i;
  while (j < rest->size() && !IsSpace((*rest)[j])) ++j;
  std::string_view token = rest->substr(i, j - i);
  rest->remove_prefix(j);
  return token;
}

bool ParseHex(std::string_view s, uint32_t* out) {
  if (s.empty() || s.size() > 8) return false;
  uint32_t v = 0;
  for (char c : s) {
    const int h = HexValue(c);
    if (h < 0) return false;
    v = (v << 4) | static_cast<uint32_t>(h);
  }
  *out = v;
  return true;
}

// "(seconds.micro)": digits, one '.', digits.
bool ParseStamp(std::string_view token, double* stamp) {
  if (token.size() < 3 || token.front() != '(' || token.back() != ')') return false;
  const std::string_view body = token.substr(1, token.size() - 2);
  if (body.size() > 40) return false;
  int dots = 0;
  for (char c : body) {
    if (c == '.') {
      ++dots;
    } else if (c < '0' || c > '9') {
      return false;
    }
  }
  if (dots != 1 || body.front() == '.' || body.back() == '.') return false;
  char buf[48];
  std::memcpy(buf, body.data(), body.size());
  buf[body.size()] = '\0';
  *stamp = std::strtod(buf, nullptr);
  return std::isfinite(*stamp);
}

CandumpLine Bad(std::string* error, const char* what) {
  if (error != nullptr) *error = what;
  return CandumpLine::kBad;
}

}  // namespace

size_t FormatCandumpLine(const CanFrame& frame, double stamp, const char* iface, char* buf, size_t size) {
  const SplitStamp t = SplitMicroseconds(stamp, int64_t{9999999999});
  int n = std::snprintf(buf, size, "(%010lld.%06d) %s %03X#", static_cast<long long>(t.seconds),
                        t.microseconds, iface, static_cast<unsigned>(frame.id & kMaxStandardId));
  if (n < 0 || static_cast<size_t>(n) >= size) return 0;
  size_t len = static_cast<size_t>(n);
  const int dlc = frame.dlc > kMaxDlc ? kMaxDlc : frame.dlc;
  if (len + 2 * dlc + 2 > size) return 0;
  for (int i = 0; i < dlc; ++i) {
    buf[len++] = kHex[frame.data[i] >> 4];
    buf[len++] = kHex[frame.data[i] & 0xF];
  }
  buf[len++] = '\n';
  buf[len] = '\0';
  return len;
}

CandumpLine ParseCandumpLine(std::string_view line, CanFrame* frame, double* stamp, std::string* error) {
  std::string_view rest = line;
  const std::string_view stamp_token = NextToken(&rest);
  if (stamp_token.empty()) return CandumpLine::kBlank;
  const std::string_view iface = NextToken(&rest);
  const std::string_view body = NextToken(&rest);
  const std::string_view direction = NextToken(&rest);  // newer candump may add R/T
  if (!NextToken(&rest).empty() || (!direction.empty() && direction != "R" && direction != "T")) {
    return Bad(error, "extra fields after the frame (expected '(stamp) iface ID#DATA')");
  }
  double t = 0.0;
  if (!ParseStamp(stamp_token, &t)) return Bad(error, "time stamp is not '(seconds.fraction)'");
  if (iface.empty() || body.empty()) return Bad(error, "expected '(stamp) iface ID#DATA'");
  const size_t hash = body.find('#');
  if (hash == std::string_view::npos) return Bad(error, "frame has no '#' between ID and data");
  uint32_t id = 0;
  if (!ParseHex(body.substr(0, hash), &id)) return Bad(error, "frame ID is not hexadecimal");
  std::string_view data = body.substr(hash + 1);
  if (hash == 8) {
    // 29-bit ID or error frame: well-formed, not ours.
    return CandumpLine::kOther;
  }
  if (hash != 3) return Bad(error, "frame ID must have 3 (11-bit) or 8 (29-bit) hex digits");
  if (id > kMaxStandardId) return Bad(error, "11-bit frame ID above 0x7FF");
  if (!data.empty() && (data.front() == '#' || data.front() == 'R' || data.front() == 'r')) {
    return CandumpLine::kOther;  // CAN FD or remote frame
  }
  const size_t underscore = data.find('_');
  if (underscore != std::string_view::npos) {
    return CandumpLine::kOther;  // 8 bytes with a raw DLC code 9..15
  }
  if (data.size() % 2 != 0) return Bad(error, "odd number of hex digits in the data");
  if (data.size() > 2 * kMaxDlc) return Bad(error, "more than 8 data bytes in a classic CAN frame");
  CanFrame f;
  f.id = id;
  f.dlc = static_cast<uint8_t>(data.size() / 2);
  for (int i = 0; i < f.dlc; ++i) {
    const int hi = HexValue(data[2 * i]), lo = HexValue(data[2 * i + 1]);
    if (hi < 0 || lo < 0) return Bad(error, "data is not hexadecimal");
    f.data[i] = static_cast<uint8_t>(hi << 4 | lo);
  }
  *frame = f;
  *stamp = t;
  return CandumpLine::kFrame;
}

Status CandumpSinkOptions::Validate() const {
  if (path.empty()) return Status::InvalidInput("candump log: no path given");
  if (iface_name.empty() || iface_name.size() > 15) {
    return Status::InvalidInput("candump log: interface name must have 1..15 characters");
  }
  for (char c : iface_name) {
    if (IsSpace(c) || c == '#' || c == '(' || c == ')') {
      return Status::InvalidInput("candump log: interface name '" + iface_name +
                                  "' must not contain spaces, '#' or parentheses");
    }
  }
  if (flush_every_frames < 1) return Status::InvalidInput("candump log: flush_every_frames must be >= 1");
  return Status::Ok();
}

StatusOr<std::unique_ptr<CandumpSink>> CandumpSink::Open(const CandumpSinkOptions& options) {
  Status valid = options.Validate();
  if (!valid.ok()) return valid;
  StatusOr<std::unique_ptr<AtomicFileWriter>> file = AtomicFileWriter::Open(options.path);
  if (!file.ok()) return file.status();
  return std::unique_ptr<CandumpSink>(new CandumpSink(options, std::move(file).value()));
}

CandumpSink::CandumpSink(const CandumpSinkOptions& options, std::unique_ptr<AtomicFileWriter> file)
    : options_(options), name_("candump:" + options.path), file_(std::move(file)) {}

CandumpSink::~CandumpSink() = default;

SendResult CandumpSink::Send(const CanFrame& frame, double stamp) {
  if (closed_) return Count(SendResult::kDroppedError);
  char line[kCandumpLineMax];
  const size_t len = FormatCandumpLine(frame, stamp, options_.iface_name.c_str(), line, sizeof(line));
  if (len == 0 || std::fwrite(line, 1, len, file_->file()) != len) {
    write_failed_ = true;
    return Count(SendResult::kDroppedError);
  }
  if (++since_flush_ >= options_.flush_every_frames) {
    since_flush_ = 0;
    if (std::fflush(file_->file()) != 0) write_failed_ = true;
  }
  return Count(SendResult::kSent);
}

Status CandumpSink::Close() {
  if (closed_) return Status::Ok();
  closed_ = true;
  if (write_failed_) {
    // Never leave a log with holes under the real name; the temp file goes with file_.
    file_.reset();
    return Status::IoError(options_.path + ": writing the candump log failed (" +
                           std::to_string(counters_.dropped_error) + " frames lost); not written");
  }
  return file_->Commit();
}

}  // namespace reflo::can
