// tests/support/prometheus.h: scrape a /metrics endpoint (a plain HTTP/1.0
// GET on a socket) and read its samples, for the tests of the server's
// metrics and of the codes it counts.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>
#include <string>

#include "absl/status/statusor.h"
#include "gtest/gtest.h"

namespace ogskel::testing_support {

// HttpGet fetches http://127.0.0.1:port/path with HTTP/1.0 (the server closes
// the connection after the answer) and returns the body of a 200 answer.
inline absl::StatusOr<std::string> HttpGet(int port, const std::string& path) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return absl::InternalError("socket() failed");
  timeval timeout{30, 0};  // a hung endpoint fails the test instead of hanging it
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return absl::UnavailableError("cannot connect to 127.0.0.1:" + std::to_string(port));
  }
  const std::string request = "GET " + path + " HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n";
  if (::send(fd, request.data(), request.size(), MSG_NOSIGNAL) !=
      static_cast<ssize_t>(request.size())) {
    ::close(fd);
    return absl::UnavailableError("send failed");
  }
  std::string answer;
  char buf[4096];
  ssize_t n;
  while ((n = ::recv(fd, buf, sizeof buf, 0)) > 0) answer.append(buf, static_cast<size_t>(n));
  ::close(fd);
  if (n < 0) return absl::DeadlineExceededError("recv failed or timed out");
  const std::size_t body = answer.find("\r\n\r\n");
  if (answer.rfind("HTTP/1.", 0) != 0 || body == std::string::npos) {
    return absl::InternalError("not an HTTP answer: " + answer.substr(0, 200));
  }
  if (answer.find(" 200 ") == std::string::npos || answer.find(" 200 ") > answer.find("\r\n")) {
    return absl::InternalError("HTTP error: " + answer.substr(0, answer.find("\r\n")));
  }
  return answer.substr(body + 4);
}

// Samples maps each sample of an exposition text, `name{labels}`, to its
// value; `helped` collects the names that have a non-empty # HELP line.
struct Samples {
  std::map<std::string, double> values;
  std::map<std::string, std::string> help;

  static Samples Parse(const std::string& text) {
    Samples s;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
      if (line.rfind("# HELP ", 0) == 0) {
        const std::string rest = line.substr(7);
        const std::size_t space = rest.find(' ');
        s.help[rest.substr(0, space)] = space == std::string::npos ? "" : rest.substr(space + 1);
        continue;
      }
      if (line.empty() || line[0] == '#') continue;
      const std::size_t space = line.rfind(' ');
      s.values[line.substr(0, space)] = std::strtod(line.c_str() + space + 1, nullptr);
    }
    return s;
  }

  // NonZero lists every sample whose name starts with `prefix` and whose value
  // is not 0, as " key=value" each (for a failure's message: which codes
  // moved).
  std::string NonZero(const std::string& prefix) const {
    std::string out;
    for (const auto& [key, value] : values) {
      if (key.rfind(prefix, 0) == 0 && value != 0) out += " " + key + "=" + std::to_string(value);
    }
    return out;
  }

  // At is the value of `key`; a missing sample fails the test.
  double At(const std::string& key) const {
    auto it = values.find(key);
    if (it == values.end()) {
      ADD_FAILURE() << "no sample " << key;
      return std::nan("");
    }
    return it->second;
  }
};

inline std::string JobsKey(const char* code) { return std::string("ogskel_jobs_total{code=\"") + code + "\"}"; }

}  // namespace ogskel::testing_support
