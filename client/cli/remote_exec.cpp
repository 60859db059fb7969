#include "remote_exec.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "absl/strings/str_cat.h"
#include "common.h"

namespace ogskel::cli {
namespace {

// main's argv, with the terminating null execv needs.
std::vector<char*>& CommandLine() {
  static std::vector<char*> argv;
  return argv;
}

}  // namespace

void RememberCommandLine(int argc, char** argv) {
  CommandLine().assign(argv, argv + argc);
  CommandLine().push_back(nullptr);
}

int RunInRemoteBinary() {
  std::vector<char*>& argv = CommandLine();
  if (argv.size() < 2) return Failure("internal error: the command line to pass to ogskel-remote was not kept");
  // The executable's own path, not argv[0] (which may be a bare name found on
  // PATH, or anything the caller chose).
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) {
    return Failure(absl::StrCat("this command talks to an ogskel service through ", kRemoteBinaryName,
                                ", but ogskel cannot find its own directory (/proc/self/exe: ",
                                error.message(), ")"));
  }
  const std::string remote = (self.parent_path() / kRemoteBinaryName).string();
  std::fflush(stdout);
  std::fflush(stderr);
  ::execv(remote.c_str(), argv.data());
  const int exec_error = errno;
  return Failure(absl::StrCat("this command talks to an ogskel service through ", remote, ": ",
                              std::strerror(exec_error),
                              " (it is installed next to ogskel by a build with OGSKEL_BUILD_SERVICE=ON)"));
}

}  // namespace ogskel::cli
