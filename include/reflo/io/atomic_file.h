// Output files are written to a temporary file beside the target and renamed
// on Commit(), so that a failed run never leaves a half-written output.
#ifndef REFLO_IO_ATOMIC_FILE_H_
#define REFLO_IO_ATOMIC_FILE_H_

#include <cstdio>
#include <memory>
#include <string>

#include "reflo/common/status.h"

namespace reflo {

class AtomicFileWriter {
 public:
  // Creates "<path>.tmp.<pid>.<n>" in the target's folder. Fails (kInvalidInput)
  // when path is empty or a directory, kIoError when the folder is not writable.
  static StatusOr<std::unique_ptr<AtomicFileWriter>> Open(const std::string& path);
  ~AtomicFileWriter();  // removes the temporary file unless Commit() succeeded
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  std::FILE* file() { return file_; }
  const std::string& path() const { return path_; }
  // Flushes, fsyncs, closes and renames onto the target.
  Status Commit();

 private:
  AtomicFileWriter(std::string path, std::string tmp_path, std::FILE* file);
  std::string path_;
  std::string tmp_path_;
  std::FILE* file_ = nullptr;
  bool committed_ = false;
};

// Convenience for small files.
Status WriteFileAtomically(const std::string& path, const std::string& content);

}  // namespace reflo

#endif  // REFLO_IO_ATOMIC_FILE_H_
