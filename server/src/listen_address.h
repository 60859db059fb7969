// listen_address.h: the host:port addresses the server listens on
// (--address, --metrics-address), checked before anything binds: gRPC reads
// a port above 65535 modulo 2^16 and civetweb an IPv4 octet above 255 modulo
// 256, so a typo would otherwise listen somewhere else. No gRPC here.
#pragma once

#include <string>

#include "absl/status/status.h"

namespace ogskel::server {

// ValidateListenAddress checks `address` (the value of `flag`, e.g.
// "--address") is host:port: host an IPv4 address in dotted-quad form, an
// IPv6 address in brackets, or a host name (letters, digits, '-', '.'); port
// 0 .. 65535 in decimal. InvalidArgument naming the flag, the value and what
// is wrong otherwise.
absl::Status ValidateListenAddress(const char* flag, const std::string& address);

// CheckPortFree binds (and closes) every address `address` resolves to,
// without SO_REUSEPORT, so a port some other process listens on is refused
// with its reason ("Address already in use") instead of gRPC's bare failure.
// OK for port 0. Unavailable naming the flag and the address otherwise.
absl::Status CheckPortFree(const char* flag, const std::string& address);

}  // namespace ogskel::server
