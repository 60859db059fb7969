// common.h: exit codes, error reporting and small helpers shared by the commands.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "args.h"

namespace ogskel::cli {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;  // a file could not be read/written, a run failed
constexpr int kExitUsage = 2;    // bad command line

// The most points a local run reads by default (--max-points): the same as
// ogskel-server's --max-points default, so a cloud the service would refuse
// is refused locally too (tests/cli checks that the two agree).
constexpr std::uint64_t kDefaultMaxPoints = 20'000'000;

// Prints "ogskel: <message>\nTry 'ogskel <command> --help'." to stderr and
// returns kExitUsage. An empty command points at 'ogskel --help'.
int UsageError(std::string_view command, std::string_view message);
int UsageError(std::string_view command, const absl::Status& status);

// Prints "ogskel: <message>" to stderr and returns kExitFailure.
int Failure(std::string_view message);

// The message of a failed file operation, prefixed with "<path>: " unless it
// already names the file.
std::string FileError(std::string_view path, const absl::Status& status);

// Parses argv with `specs` (a "help"/-h switch is added); on error prints the
// usage error and returns false with *exit_code set.
bool ParseCommandLine(std::string_view command, std::vector<OptionSpec> specs,
                      const std::vector<std::string>& argv, Args* args, int* exit_code);

// Lower-case extension without the dot ("" when none): "a/b.PLY" -> "ply".
std::string Extension(std::string_view path);

}  // namespace ogskel::cli
