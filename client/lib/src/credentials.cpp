#include "credentials.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <memory>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"

namespace ogskel::client_internal {
namespace {

// ReadSmallFile reads a PEM or token file for Create; errors name `what` and
// the path, never the content. Only a regular file: a FIFO would block
// open() (and Create with it) until something writes to it, and the size
// cap stops a device such as /dev/zero being read at all.
absl::StatusOr<std::string> ReadSmallFile(const char* what, const std::string& path) {
  constexpr std::size_t kMaxBytes = 1u << 20;
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(what, " ", path, ": cannot open: ", std::strerror(errno)));
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    return absl::InvalidArgumentError(absl::StrCat(what, " ", path, ": not a regular file"));
  }
  std::string data(kMaxBytes + 1, '\0');
  std::size_t n = 0;
  while (n < data.size()) {
    const ssize_t got = ::read(fd, data.data() + n, data.size() - n);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) return absl::InvalidArgumentError(absl::StrCat(what, " ", path, ": cannot read"));
    if (got == 0) break;
    n += static_cast<std::size_t>(got);
  }
  data.resize(n);
  if (data.size() > kMaxBytes)
    return absl::InvalidArgumentError(absl::StrCat(what, " ", path, ": larger than 1 MiB"));
  if (data.empty()) return absl::InvalidArgumentError(absl::StrCat(what, " ", path, ": empty file"));
  return data;
}

// ReadPem reads a PEM file and checks that it holds a block whose label ends
// in `label` ("CERTIFICATE", "PRIVATE KEY"). Only a first check: gRPC parses
// the files when it connects and fails the call with UNAVAILABLE if they
// are broken in another way.
absl::StatusOr<std::string> ReadPem(const char* what, const std::string& path,
                                    const char* label) {
  absl::StatusOr<std::string> pem = ReadSmallFile(what, path);
  if (!pem.ok()) return pem;
  if (!absl::StrContains(*pem, "-----BEGIN ") ||
      !absl::StrContains(*pem, absl::StrCat(label, "-----"))) {
    return absl::InvalidArgumentError(
        absl::StrCat(what, " ", path, ": no PEM ", absl::AsciiStrToLower(label), " in it"));
  }
  return pem;
}

}  // namespace

absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> ChannelCredentials(
    const ClientOptions& o) {
  const bool tls = o.tls || !o.tls_ca_file.empty() || !o.tls_cert_file.empty() ||
                   !o.tls_key_file.empty() || !o.tls_server_name.empty();
  if (!tls) return grpc::InsecureChannelCredentials();
  if (o.tls_cert_file.empty() != o.tls_key_file.empty()) {
    return absl::InvalidArgumentError(
        "the TLS client certificate and key files must be given together");
  }
  grpc::SslCredentialsOptions ssl;
  if (!o.tls_ca_file.empty()) {
    absl::StatusOr<std::string> ca = ReadPem("TLS CA file", o.tls_ca_file, "CERTIFICATE");
    if (!ca.ok()) return ca.status();
    ssl.pem_root_certs = std::move(*ca);
  }
  if (!o.tls_cert_file.empty()) {
    absl::StatusOr<std::string> cert =
        ReadPem("TLS client certificate file", o.tls_cert_file, "CERTIFICATE");
    if (!cert.ok()) return cert.status();
    absl::StatusOr<std::string> key = ReadPem("TLS client key file", o.tls_key_file, "PRIVATE KEY");
    if (!key.ok()) return key.status();
    ssl.pem_cert_chain = std::move(*cert);
    ssl.pem_private_key = std::move(*key);
  }
  return grpc::SslCredentials(ssl);
}

absl::StatusOr<std::string> Authorization(const ClientOptions& o) {
  if (!o.auth_token.empty() && !o.auth_token_file.empty())
    return absl::InvalidArgumentError("give auth_token or auth_token_file, not both");
  std::string token = o.auth_token;
  std::string source = "the token";
  if (!o.auth_token_file.empty()) {
    absl::StatusOr<std::string> data = ReadSmallFile("token file", o.auth_token_file);
    if (!data.ok()) return data.status();
    token = std::string(absl::StripTrailingAsciiWhitespace(*data));
    source = absl::StrCat("token file ", o.auth_token_file, ": the token");
    if (token.empty()) return absl::InvalidArgumentError(absl::StrCat(source, " is empty"));
  }
  if (token.empty()) return std::string();
  for (char c : token) {
    if (c < 0x20 || c > 0x7e) {
      return absl::InvalidArgumentError(absl::StrCat(
          source, " has a character a header cannot carry (only printable ASCII)"));
    }
  }
  return absl::StrCat("Bearer ", token);
}

}  // namespace ogskel::client_internal
