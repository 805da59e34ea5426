#include "text_util.h"

#include <sys/stat.h>

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>

namespace reflo::io_internal {

Status InputError(const std::string& path, long line, const std::string& message) {
  return Status::InvalidInput(Where(path, line) + ": " + message);
}

namespace {
// Tokens longer than this are not numbers any file of ours contains.
constexpr size_t kMaxNumberLength = 64;

bool CopyToken(std::string_view token, char* buffer) {
  if (token.empty() || token.size() >= kMaxNumberLength) return false;
  std::memcpy(buffer, token.data(), token.size());
  buffer[token.size()] = '\0';
  // strtod/strtol skip leading white space; a token with any is not a number.
  return !(buffer[0] == ' ' || buffer[0] == '\t' || buffer[0] == '\n' || buffer[0] == '\r' ||
           buffer[0] == '\v' || buffer[0] == '\f');
}
}  // namespace

bool ParseDouble(std::string_view token, double* value) {
  char buffer[kMaxNumberLength];
  if (!CopyToken(token, buffer)) return false;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(buffer, &end);
  if (end != buffer + token.size()) return false;
  // Overflow to +-HUGE_VAL is an error; underflow to a tiny value is fine.
  if (errno == ERANGE && (v == HUGE_VAL || v == -HUGE_VAL)) return false;
  *value = v;
  return true;
}

bool ParseInt(std::string_view token, int* value) {
  char buffer[kMaxNumberLength];
  if (!CopyToken(token, buffer)) return false;
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(buffer, &end, 10);
  if (end != buffer + token.size() || errno == ERANGE || v < INT_MIN || v > INT_MAX) return false;
  *value = static_cast<int>(v);
  return true;
}

namespace {
bool IsSpace(char c) { return c == ' ' || c == '\t'; }
}  // namespace

void SplitWhitespace(std::string_view line, std::vector<std::string_view>* fields) {
  fields->clear();
  size_t i = 0;
  const size_t n = line.size();
  while (i < n) {
    while (i < n && IsSpace(line[i])) ++i;
    if (i >= n) break;
    const size_t start = i;
    while (i < n && !IsSpace(line[i])) ++i;
    fields->push_back(line.substr(start, i - start));
  }
}

void SplitChar(std::string_view line, char sep, std::vector<std::string_view>* fields) {
  fields->clear();
  size_t start = 0;
  while (true) {
    const size_t pos = line.find(sep, start);
    if (pos == std::string_view::npos) {
      fields->push_back(line.substr(start));
      return;
    }
    fields->push_back(line.substr(start, pos - start));
    start = pos + 1;
  }
}

int CountWhitespaceFields(std::string_view line) {
  int count = 0;
  bool in_field = false;
  for (char c : line) {
    const bool space = IsSpace(c);
    if (!space && !in_field) ++count;
    in_field = !space;
  }
  return count;
}

std::string_view Trim(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && IsSpace(s[b])) ++b;
  while (e > b && IsSpace(s[e - 1])) --e;
  return s.substr(b, e - b);
}

bool IsBlank(std::string_view line) { return Trim(line).empty(); }

Status CheckInputFile(const std::string& path) {
  if (path.empty()) return Status::InvalidInput("empty file name");
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) {
    if (errno == ENOENT || errno == ENOTDIR) return Status::NotFound(path + ": no such file");
    return InputError(path, 0, std::strerror(errno));
  }
  if (S_ISDIR(st.st_mode)) return InputError(path, 0, "is a directory, not a file");
  if (S_ISREG(st.st_mode) && st.st_size == 0) return InputError(path, 0, "empty file");
  return Status::Ok();
}

StatusOr<std::unique_ptr<LineReader>> LineReader::Open(const std::string& path) {
  Status s = CheckInputFile(path);
  if (!s.ok()) return s;
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) return InputError(path, 0, std::string("cannot open: ") + std::strerror(errno));
  return std::unique_ptr<LineReader>(new LineReader(path, file));
}

LineReader::~LineReader() {
  if (file_ != nullptr) std::fclose(file_);
  std::free(buffer_);
}

bool LineReader::Next(std::string_view* line) {
  const ssize_t n = ::getline(&buffer_, &capacity_, file_);
  if (n < 0) return false;
  ++line_number_;
  size_t len = static_cast<size_t>(n);
  if (len > 0 && buffer_[len - 1] == '\n') --len;
  if (len > 0 && buffer_[len - 1] == '\r') --len;
  *line = std::string_view(buffer_, len);
  return true;
}

Status LineReader::status() const {
  if (std::ferror(file_)) return Status::IoError(path_ + ": read error");
  return Status::Ok();
}

}  // namespace reflo::io_internal
