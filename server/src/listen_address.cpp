#include "listen_address.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <memory>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"

namespace ogskel::server {
namespace {

struct HostPort {
  std::string host;
  std::string port;
  bool bracketed = false;  // [IPv6]
};

// Split splits host:port or [host]:port; false when neither form fits.
bool Split(const std::string& address, HostPort* out) {
  std::size_t colon;
  if (!address.empty() && address.front() == '[') {
    const std::size_t close = address.find(']');
    if (close == std::string::npos || close + 1 >= address.size() || address[close + 1] != ':') {
      return false;
    }
    out->host = address.substr(1, close - 1);
    out->bracketed = true;
    colon = close + 1;
  } else {
    colon = address.rfind(':');
    if (colon == std::string::npos) return false;
    out->host = address.substr(0, colon);
    // Bare IPv6 (several colons) is ambiguous: it must be bracketed.
    if (out->host.find(':') != std::string::npos) return false;
  }
  out->port = address.substr(colon + 1);
  return true;
}

bool IsHostName(const std::string& host) {
  if (host.size() > 253) return false;
  for (absl::string_view label : absl::StrSplit(host, '.')) {
    if (label.empty() || label.size() > 63 || label.front() == '-' || label.back() == '-') {
      return false;
    }
    for (char c : label) {
      if (!absl::ascii_isalnum(static_cast<unsigned char>(c)) && c != '-') return false;
    }
  }
  return true;
}

bool LooksNumeric(const std::string& host) {
  return host.find_first_not_of("0123456789.") == std::string::npos;
}

}  // namespace

absl::Status ValidateListenAddress(const char* flag, const std::string& address) {
  const std::string what = absl::StrCat(flag, "=", address, ": ");
  if (address.empty()) return absl::InvalidArgumentError(absl::StrCat(flag, " must not be empty"));
  HostPort hp;
  if (!Split(address, &hp)) {
    return absl::InvalidArgumentError(absl::StrCat(
        what, "must be host:port (an IPv4 address, [IPv6] or a host name, and a port)"));
  }
  int port = -1;
  if (!hp.port.empty() && hp.port.size() <= 5 &&
      hp.port.find_first_not_of("0123456789") == std::string::npos) {
    port = std::stoi(hp.port);
  }
  if (port < 0 || port > 65535) {
    return absl::InvalidArgumentError(
        absl::StrCat(what, "the port must be 0 .. 65535 (0: any free port), not '", hp.port, "'"));
  }
  if (hp.host.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat(what, "the host is missing (0.0.0.0: every IPv4 address, [::]: every one)"));
  }
  if (hp.bracketed) {
    in6_addr a6;
    if (inet_pton(AF_INET6, hp.host.c_str(), &a6) != 1) {
      return absl::InvalidArgumentError(
          absl::StrCat(what, "'", hp.host, "' is not an IPv6 address"));
    }
  } else if (LooksNumeric(hp.host)) {
    // Only the dotted quad with octets 0 .. 255; inet_aton would also take
    // "1.2.3" or "0x7f.1".
    in_addr a4;
    if (inet_pton(AF_INET, hp.host.c_str(), &a4) != 1) {
      return absl::InvalidArgumentError(absl::StrCat(
          what, "'", hp.host, "' is not an IPv4 address (four numbers 0 .. 255)"));
    }
  } else if (!IsHostName(hp.host)) {
    return absl::InvalidArgumentError(absl::StrCat(what, "'", hp.host, "' is not a host name"));
  }
  return absl::OkStatus();
}

absl::Status CheckPortFree(const char* flag, const std::string& address) {
  HostPort hp;
  if (!Split(address, &hp) || hp.port == "0") return absl::OkStatus();
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* found = nullptr;
  if (const int rc = getaddrinfo(hp.host.c_str(), hp.port.c_str(), &hints, &found); rc != 0) {
    return absl::UnavailableError(
        absl::StrCat("cannot listen on ", flag, "=", address, ": ", gai_strerror(rc)));
  }
  std::unique_ptr<addrinfo, decltype(&freeaddrinfo)> list(found, &freeaddrinfo);
  int bound = 0;
  std::string failure;
  for (const addrinfo* a = found; a != nullptr; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) continue;
    const int one = 1;
    // As gRPC and civetweb do, so that a socket in TIME_WAIT is no conflict;
    // no SO_REUSEPORT, so a listening socket is.
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (a->ai_family == AF_INET6) ::setsockopt(fd, IPPROTO_IPV6, IPV6_V6ONLY, &one, sizeof one);
    if (::bind(fd, a->ai_addr, a->ai_addrlen) == 0) {
      ++bound;
    } else {
      const int err = errno;
      if (err == EADDRINUSE || failure.empty()) failure = std::strerror(err);
      if (err == EADDRINUSE) {
        ::close(fd);
        return absl::UnavailableError(absl::StrCat(
            "cannot listen on ", flag, "=", address, ": port ", hp.port,
            " is in use (", failure, "): is another server running there?"));
      }
    }
    ::close(fd);
  }
  if (bound == 0) {
    return absl::UnavailableError(absl::StrCat("cannot listen on ", flag, "=", address, ": ",
                                               failure.empty() ? "no usable address" : failure,
                                               " (is the address this host's?)"));
  }
  return absl::OkStatus();
}

}  // namespace ogskel::server
