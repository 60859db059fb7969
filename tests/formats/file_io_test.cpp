// WriteFileAtomically: a failed write leaves the old file and nothing else.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "ogskel/formats/file_io.h"
#include "test_util.h"

namespace ogskel::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::Msg;

std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

fs::path FreshDir(const std::string& name) {
  const fs::path dir = fs::path(testing::TempPath(name));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(formats_WriteFileAtomically, ReplacesTheFileWhole) {
  const fs::path dir = FreshDir("replace");
  const std::string path = (dir / "out.json").string();
  ASSERT_TRUE(WriteFileAtomically(path, "old").ok());
  ASSERT_TRUE(WriteFileAtomically(path, "new contents").ok());
  EXPECT_EQ(Read(path), "new contents");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
}

// In a child process (the limit and the signal disposition stay there):
// RLIMIT_FSIZE of 2 KiB, a 1 MiB write.
TEST(formats_WriteFileAtomically, AFailedWriteKeepsTheOldFileAndLeavesNothing) {
  const fs::path dir = FreshDir("fsize");
  const std::string path = (dir / "out.json").string();
  ASSERT_TRUE(WriteFileAtomically(path, "the old skeleton").ok());
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    rlimit limit{2048, 2048};
    setrlimit(RLIMIT_FSIZE, &limit);
    absl::Status s = WriteFileAtomically(path, std::string(1 << 20, 'x'));
    const bool named = Msg(s).find(path) != std::string::npos &&
                       Msg(s).find("File too large") != std::string::npos;
    _exit(s.ok() ? 1 : named ? 0 : 2);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "1: the write succeeded; 2: the error did not name the file";
  EXPECT_EQ(Read(path), "the old skeleton");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1)
      << "a temporary file was left behind";
}

TEST(formats_WriteFileAtomically, ErrorsNameThePath) {
  const fs::path dir = FreshDir("errors");
  absl::Status s = WriteFileAtomically((dir / "missing" / "x.json").string(), "x");
  EXPECT_EQ(s.code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(Msg(s), HasSubstr("missing/x.json: cannot create"));
  fs::create_directories(dir / "sub");
  s = WriteFileAtomically((dir / "sub").string(), "x");  // a directory is not replaced
  EXPECT_FALSE(s.ok());
  EXPECT_TRUE(fs::is_directory(dir / "sub"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
}

}  // namespace
}  // namespace ogskel::io
