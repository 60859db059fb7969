#include "common.h"

#include <cctype>
#include <cstdio>
#include <filesystem>

#include "absl/strings/str_cat.h"

namespace ogskel::cli {

int UsageError(std::string_view command, std::string_view message) {
  const std::string help = command.empty() ? "ogskel --help" : absl::StrCat("ogskel ", std::string(command), " --help");
  std::fprintf(stderr, "ogskel: %.*s\nTry '%s'.\n", static_cast<int>(message.size()),
               message.data(), help.c_str());
  return kExitUsage;
}

int UsageError(std::string_view command, const absl::Status& status) {
  return UsageError(command, std::string(status.message()));
}

int Failure(std::string_view message) {
  std::fprintf(stderr, "ogskel: %.*s\n", static_cast<int>(message.size()), message.data());
  return kExitFailure;
}

std::string FileError(std::string_view path, const absl::Status& status) {
  const std::string message(status.message());
  if (message.find(path) != std::string::npos) return message;
  return absl::StrCat(std::string(path), ": ", message);
}

bool ParseCommandLine(std::string_view command, std::vector<OptionSpec> specs,
                      const std::vector<std::string>& argv, Args* args, int* exit_code) {
  specs.push_back({"help", 'h', false});
  absl::StatusOr<Args> parsed = Args::Parse(specs, argv);
  if (!parsed.ok()) {
    *exit_code = UsageError(command, parsed.status());
    return false;
  }
  *args = *std::move(parsed);
  return true;
}

std::string Extension(std::string_view path) {
  std::string ext = std::filesystem::path(path).extension().string();
  if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace ogskel::cli
