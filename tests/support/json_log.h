// tests/support/json_log.h: read the server's JSON log lines
// (--log-format json): one flat object per line.
#pragma once

#include <sstream>
#include <string>
#include <vector>

namespace ogskel::testing_support {

// JsonField returns the value of `key` in one JSON log line of the server
// (`"key":"text"` -> text, `"key":123` -> 123), or "" when absent. Enough for
// the server's own flat lines, whose keys never appear inside values.
inline std::string JsonField(const std::string& line, const std::string& key) {
  const std::string needle = "\"" + key + "\":";
  const std::size_t at = line.find(needle);
  if (at == std::string::npos) return "";
  std::size_t begin = at + needle.size();
  if (begin < line.size() && line[begin] == '"') {
    std::string out;
    for (std::size_t i = begin + 1; i < line.size() && line[i] != '"'; ++i) {
      if (line[i] == '\\' && i + 1 < line.size()) ++i;
      out.push_back(line[i]);
    }
    return out;
  }
  std::size_t end = begin;
  while (end < line.size() && line[end] != ',' && line[end] != '}') ++end;
  return line.substr(begin, end - begin);
}

// JsonLogLines returns the complete JSON lines of `log` whose event is
// `event` (all complete lines when `event` is empty).
inline std::vector<std::string> JsonLogLines(const std::string& log, const std::string& event) {
  std::vector<std::string> out;
  std::istringstream in(log);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line.front() != '{' || line.back() != '}') continue;
    if (event.empty() || JsonField(line, "event") == event) out.push_back(line);
  }
  return out;
}

}  // namespace ogskel::testing_support
