// tests/support/stderr_capture.h: capture what the process writes to fd 2
// (where the server's log goes) in a file, for tests that read the log of an
// in-process server.
#pragma once

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace ogskel::testing_support {

// StderrCapture sends fd 2 (where the server's log goes) to a file until
// Stop().
class StderrCapture {
 public:
  explicit StderrCapture(const std::filesystem::path& file) : path_(file) {
    std::fflush(stderr);
    saved_ = ::dup(2);
    std::FILE* f = std::fopen(path_.c_str(), "wb");
    ::dup2(::fileno(f), 2);
    std::fclose(f);
  }
  ~StderrCapture() { Stop(); }
  std::string Stop() {
    if (saved_ >= 0) {
      std::fflush(stderr);
      ::dup2(saved_, 2);
      ::close(saved_);
      saved_ = -1;
    }
    std::ifstream in(path_, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }

 private:
  std::filesystem::path path_;
  int saved_ = -1;
};

}  // namespace ogskel::testing_support
