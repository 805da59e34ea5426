#include "reflo/io/atomic_file.h"

#include <gtest/gtest.h>

#include "test_util.h"

namespace reflo {
namespace {

using testing::Exists;
using testing::ReadText;
using testing::TempDir;
using testing::WriteText;

TEST(AtomicFileWriter, CommitCreatesTargetAndRemovesTemp) {
  TempDir dir;
  const std::string path = dir.File("out.txt");
  auto writer = AtomicFileWriter::Open(path);
  ASSERT_TRUE(writer.ok()) << writer.status().message();
  std::fputs("hello\n", (*writer)->file());
  EXPECT_FALSE(Exists(path)) << "the target must not appear before Commit()";
  ASSERT_TRUE((*writer)->Commit().ok());
  EXPECT_EQ(ReadText(path), "hello\n");
  writer->reset();
  EXPECT_EQ(dir.Files(), std::vector<std::string>{"out.txt"});
}

TEST(AtomicFileWriter, DestructorWithoutCommitLeavesNothing) {
  TempDir dir;
  const std::string path = dir.File("out.txt");
  {
    auto writer = AtomicFileWriter::Open(path);
    ASSERT_TRUE(writer.ok());
    std::fputs("partial", (*writer)->file());
    EXPECT_EQ(dir.Files().size(), 1u) << "a temporary file exists while writing";
  }
  EXPECT_FALSE(Exists(path));
  EXPECT_TRUE(dir.Files().empty());
}

TEST(AtomicFileWriter, FailedRunDoesNotClobberExistingTarget) {
  TempDir dir;
  const std::string path = WriteText(dir.File("out.txt"), "old content\n");
  {
    auto writer = AtomicFileWriter::Open(path);
    ASSERT_TRUE(writer.ok());
    std::fputs("new but abandoned", (*writer)->file());
  }
  EXPECT_EQ(ReadText(path), "old content\n");
  EXPECT_EQ(dir.Files().size(), 1u);
  ASSERT_TRUE(WriteFileAtomically(path, "replaced\n").ok());
  EXPECT_EQ(ReadText(path), "replaced\n");
}

TEST(AtomicFileWriter, RejectsBadTargets) {
  TempDir dir;
  EXPECT_EQ(AtomicFileWriter::Open("").status().code(), StatusCode::kInvalidInput);
  EXPECT_EQ(AtomicFileWriter::Open(dir.path()).status().code(), StatusCode::kInvalidInput);
  EXPECT_EQ(AtomicFileWriter::Open(dir.path() + "/").status().code(), StatusCode::kInvalidInput);
  const auto missing = AtomicFileWriter::Open(dir.File("no_such_folder/out.txt"));
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_NE(missing.status().message().find("no_such_folder"), std::string::npos);
  EXPECT_TRUE(dir.Files().empty());
}

TEST(AtomicFileWriter, UnwritableFolderIsIoError) {
  if (::geteuid() == 0) GTEST_SKIP() << "root can write into a read-only folder";
  TempDir dir;
  const std::string ro = dir.File("ro");
  ASSERT_EQ(::mkdir(ro.c_str(), 0555), 0);
  const auto w = AtomicFileWriter::Open(ro + "/out.txt");
  EXPECT_EQ(w.status().code(), StatusCode::kIoError);
  ::rmdir(ro.c_str());
}

TEST(AtomicFileWriter, TwoWritersForOneTargetDoNotShareATempFile) {
  TempDir dir;
  const std::string path = dir.File("out.txt");
  auto a = AtomicFileWriter::Open(path);
  auto b = AtomicFileWriter::Open(path);
  ASSERT_TRUE(a.ok() && b.ok());
  std::fputs("a", (*a)->file());
  std::fputs("b", (*b)->file());
  ASSERT_TRUE((*a)->Commit().ok());
  ASSERT_TRUE((*b)->Commit().ok());
  EXPECT_EQ(ReadText(path), "b");
}

}  // namespace
}  // namespace reflo
