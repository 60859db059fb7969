// tests/support/run_cli.h: run the built `ogskel` binary in a folder and
// collect its exit code and output (the client tests' CLI cases).
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "support/slurp.h"

namespace ogskel::testing_support {

struct CliResult {
  int code;  // exit code; -1 when killed by a signal
  std::string out, err;
};

// RunCli runs `ogskel ARGS` (ARGS as the shell splits them) in `dir`, with no
// standard input; stdout and stderr go through dir/stdout.txt, stderr.txt.
inline CliResult RunCli(const std::filesystem::path& dir, const std::string& args) {
  const std::string cmd = "cd '" + dir.string() + "' && '" OGSKEL_BIN_DIR "/ogskel' " + args +
                          " >stdout.txt 2>stderr.txt </dev/null";
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, Slurp(dir / "stdout.txt"),
          Slurp(dir / "stderr.txt")};
}

}  // namespace ogskel::testing_support
