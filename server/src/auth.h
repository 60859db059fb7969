// auth.h: the server's credentials: the TLS files (checked before gRPC sees
// them) and the bearer-token check of ogskel.v1.Skeletonizer calls. No gRPC
// types here, so the check is unit-testable on plain strings.
//
// Secrets rule: nothing in this file puts a token or key byte into a status
// message or a log line. Errors name the flag and the file only.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace ogskel::server {

// TlsFiles holds the PEM contents of --tls-cert, --tls-key and
// --tls-client-ca (the last may be empty: TLS without client certificates).
struct TlsFiles {
  std::string cert_chain;
  std::string private_key;
  std::string client_ca;
};

// LoadTlsFiles reads and parses the PEM files: the certificate chain must
// hold at least one certificate, the key must be an unencrypted private key
// matching the first certificate, the client CA bundle at least one
// certificate. Errors: InvalidArgument naming the flag and the file, e.g.
// "--tls-key /etc/k.pem: not a PEM private key (or encrypted)". gRPC itself
// would only fail at the first handshake, or abort, on such files.
absl::StatusOr<TlsFiles> LoadTlsFiles(const std::string& cert_file, const std::string& key_file,
                                      const std::string& client_ca_file);

// kMaxTokenBytes bounds the token: it travels in a header, and gRPC's default
// metadata limit is 8 KiB for all headers together.
inline constexpr std::size_t kMaxTokenBytes = 4096;

// BearerAuth checks `authorization: Bearer <token>` against the configured
// token. It keeps only the token's SHA-256 digest and compares digests in
// constant time, so neither the content nor the length of the token can be
// learnt from how long a rejection takes. Thread-safe (immutable).
class BearerAuth {
 public:
  // FromFile reads the token from `path` once [--auth-token-file]: trailing
  // whitespace (a newline) is dropped; the rest must be 1 .. kMaxTokenBytes
  // printable ASCII characters (what a header can carry). InvalidArgument
  // naming the flag and the file otherwise.
  static absl::StatusOr<BearerAuth> FromFile(const std::string& path);
  // FromToken is FromFile without the file (for tests); the same rules.
  static absl::StatusOr<BearerAuth> FromToken(std::string_view token);

  // Check takes the value of the call's `authorization` header (nullopt when
  // absent). OK for "Bearer <the token>" (scheme case-insensitive, as HTTP
  // says); otherwise Unauthenticated with "missing bearer token" (no header,
  // or not the Bearer scheme) or "invalid bearer token".
  absl::Status Check(std::optional<std::string_view> authorization) const;

 private:
  using Digest = std::array<unsigned char, 32>;
  explicit BearerAuth(const Digest& digest) : digest_(digest) {}
  Digest digest_;
};

}  // namespace ogskel::server
