// Temporary folders and error-message checks for the io tests.
#ifndef REFLO_TESTS_IO_TEST_UTIL_H_
#define REFLO_TESTS_IO_TEST_UTIL_H_

#include <dirent.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "reflo/common/status.h"

namespace reflo::testing {

// A fresh folder under $TMPDIR, removed (with its files) at the end.
class TempDir {
 public:
  TempDir() {
    const char* base = std::getenv("TMPDIR");
    std::string tmpl = std::string(base != nullptr ? base : "/tmp") + "/reflo_io_test.XXXXXX";
    std::vector<char> buf(tmpl.begin(), tmpl.end());
    buf.push_back('\0');
    const char* made = ::mkdtemp(buf.data());
    path_ = made != nullptr ? made : "";
  }
  ~TempDir() {
    for (const auto& name : Files()) std::remove((path_ + "/" + name).c_str());
    ::rmdir(path_.c_str());
  }
  const std::string& path() const { return path_; }
  std::string File(const std::string& name) const { return path_ + "/" + name; }
  // Names of the files in the folder (to find stray temporary files).
  std::vector<std::string> Files() const {
    std::vector<std::string> names;
    if (DIR* d = ::opendir(path_.c_str())) {
      while (dirent* e = ::readdir(d)) {
        const std::string n = e->d_name;
        if (n != "." && n != "..") names.push_back(n);
      }
      ::closedir(d);
    }
    return names;
  }

 private:
  std::string path_;
};

inline std::string WriteText(const std::string& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary);
  out << content;
  return path;
}

inline std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline bool Exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

// kInvalidInput with one line that starts "FILE:LINE: " (or "FILE: " for line 0).
inline ::testing::AssertionResult IsInputError(const Status& s, const std::string& file, long line) {
  if (s.code() != StatusCode::kInvalidInput) {
    return ::testing::AssertionFailure()
           << "code " << static_cast<int>(s.code()) << ", message: " << s.message();
  }
  const std::string prefix = Where(file, line) + ": ";
  if (s.message().rfind(prefix, 0) != 0) {
    return ::testing::AssertionFailure()
           << "message '" << s.message() << "' does not start with '" << prefix << "'";
  }
  if (s.message().find('\n') != std::string::npos) {
    return ::testing::AssertionFailure() << "message has more than one line: " << s.message();
  }
  if (s.message().size() <= prefix.size()) return ::testing::AssertionFailure() << "message says nothing";
  return ::testing::AssertionSuccess();
}

}  // namespace reflo::testing

#endif  // REFLO_TESTS_IO_TEST_UTIL_H_
