#include "args.h"

#include <charconv>
#include <cmath>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace ogskel::cli {
namespace {

std::string Dashed(const OptionSpec& spec) { return "--" + spec.name; }

}  // namespace

std::optional<std::uint64_t> ParseUint(std::string_view text) {
  if (text.empty() || text.front() == '-' || text.front() == '+') return std::nullopt;
  std::uint64_t value = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size()) return std::nullopt;
  return value;
}

std::optional<double> ParseDouble(std::string_view text) {
  if (text.empty() || text.front() == '+') return std::nullopt;
  double value = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size() || !std::isfinite(value))
    return std::nullopt;
  return value;
}

absl::StatusOr<Args> Args::Parse(const std::vector<OptionSpec>& specs,
                                 const std::vector<std::string>& argv) {
  Args args;
  auto set = [&](const OptionSpec& spec, std::string value) -> absl::Status {
    if (!args.values_.emplace(spec.name, std::move(value)).second)
      return absl::InvalidArgumentError(absl::StrCat("option '", Dashed(spec), "' given twice"));
    return absl::OkStatus();
  };
  bool options_done = false;
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& arg = argv[i];
    if (options_done || arg.size() < 2 || arg[0] != '-') {
      args.positionals_.push_back(arg);
      continue;
    }
    if (arg == "--") {
      options_done = true;
      continue;
    }
    const OptionSpec* spec = nullptr;
    std::optional<std::string> inline_value;
    std::string shown;
    if (arg[1] == '-') {
      const std::size_t eq = arg.find('=');
      std::string name = arg.substr(2, eq == std::string::npos ? std::string::npos : eq - 2);
      for (char& c : name) {
        if (c == '_') c = '-';
      }
      if (eq != std::string::npos) inline_value = arg.substr(eq + 1);
      for (const OptionSpec& s : specs)
        if (s.name == name) spec = &s;
      shown = "--" + name;
    } else {
      for (const OptionSpec& s : specs)
        if (s.short_name != 0 && s.short_name == arg[1]) spec = &s;
      if (arg.size() > 2) {
        inline_value = arg.substr(arg[2] == '=' ? 3 : 2);
        if (spec != nullptr && !spec->takes_value) spec = nullptr;  // no bundled switches
      }
      shown = arg.substr(0, 2);
    }
    if (spec == nullptr)
      return absl::InvalidArgumentError(absl::StrCat("unknown option '", arg[1] == '-' ? shown : arg, "'"));
    if (!spec->takes_value) {
      if (spec->inline_value) {
        // `--recenter false` would read `false` as an input file: the value
        // of such a switch goes after '='.
        if (!inline_value && i + 1 < argv.size() && (argv[i + 1] == "true" || argv[i + 1] == "false")) {
          return absl::InvalidArgumentError(absl::StrCat("option '", shown, "' takes its value after '=': write ",
                                                         shown, "=", argv[i + 1], " (a separate '", argv[i + 1],
                                                         "' would be read as an input file)"));
        }
        if (absl::Status s = set(*spec, inline_value.value_or("true")); !s.ok()) return s;
        continue;
      }
      if (inline_value)
        return absl::InvalidArgumentError(absl::StrCat("option '", shown, "' takes no value"));
      if (absl::Status s = set(*spec, ""); !s.ok()) return s;
      continue;
    }
    if (!inline_value) {
      // The next word is the value, unless there is none or it is a long option.
      if (i + 1 >= argv.size() || (argv[i + 1].size() > 2 && argv[i + 1].compare(0, 2, "--") == 0))
        return absl::InvalidArgumentError(absl::StrCat("option '", shown, "' needs a value"));
      inline_value = argv[++i];
    }
    if (absl::Status s = set(*spec, *std::move(inline_value)); !s.ok()) return s;
  }
  return args;
}

std::optional<std::string> Args::Value(std::string_view name) const {
  const auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

absl::StatusOr<std::uint64_t> Args::GetUint(std::string_view name, std::uint64_t fallback,
                                            std::uint64_t min, std::uint64_t max) const {
  const auto text = Value(name);
  if (!text) return fallback;
  const auto value = ParseUint(*text);
  if (!value)
    return absl::InvalidArgumentError(absl::StrCat("invalid value '", *text, "' for --",
                                                   std::string(name),
                                                   " (expected a whole number)"));
  if (*value < min || *value > max)
    return absl::InvalidArgumentError(absl::StrCat("--", std::string(name), " ", *text,
                                                   " is out of range (", min, " .. ", max, ")"));
  return *value;
}

absl::StatusOr<double> Args::GetDouble(std::string_view name, double fallback, double min,
                                       double max) const {
  const auto text = Value(name);
  if (!text) return fallback;
  const auto value = ParseDouble(*text);
  if (!value)
    return absl::InvalidArgumentError(absl::StrCat("invalid value '", *text, "' for --",
                                                   std::string(name), " (expected a number)"));
  if (*value < min || *value > max)
    return absl::InvalidArgumentError(absl::StrCat("--", std::string(name), " ", *text,
                                                   " is out of range (", min, " .. ", max, ")"));
  return *value;
}

}  // namespace ogskel::cli
