#include "auth.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <memory>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "logging.h"
#include "openssl/bio.h"
#include "openssl/crypto.h"
#include "openssl/err.h"
#include "openssl/evp.h"
#include "openssl/pem.h"
#include "openssl/x509.h"

namespace ogskel::server {
namespace {

// PEM bundles and keys are a few KiB; the cap keeps a wrong path such as
// /dev/zero from being read forever.
constexpr std::size_t kMaxPemBytes = 1u << 20;

// Who may read it matters for these two: a token or private key readable by
// other users of the host is worth a warning at start (not an error: a
// container's files are often 0644 and the container is the boundary).
enum class Secret { kNo, kYes };

// ReadSmallFile reads at most `max_bytes` of `path`, a regular file: a FIFO
// would block open() (and the start, with the signals that could end it
// blocked), a device such as /dev/zero never ends. Errors name `flag` and the
// file, never its content.
absl::StatusOr<std::string> ReadSmallFile(const char* flag, const std::string& path,
                                          std::size_t max_bytes, Secret secret = Secret::kNo) {
  // O_NONBLOCK: open() of a FIFO without a writer returns at once; fstat
  // then refuses it.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(flag, " ", path, ": cannot open: ", std::strerror(errno)));
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(flag, " ", path, ": cannot stat: ", std::strerror(errno)));
  }
  if (!S_ISREG(st.st_mode)) {
    return absl::InvalidArgumentError(absl::StrCat(
        flag, " ", path, ": not a regular file (a FIFO, device or directory is not read)"));
  }
  if (secret == Secret::kYes && (st.st_mode & (S_IROTH | S_IWOTH)) != 0) {
    LogLine(LogLevel::kWarn, "insecure_file")
        .Str("flag", flag)
        .Str("file", path)
        .Str("mode", absl::StrFormat("%04o", st.st_mode & 07777))
        .Str("message", "other users of this host can read it: chmod 600 (or 640 for a group)");
  }
  std::string data(max_bytes + 1, '\0');
  std::size_t n = 0;
  while (n < data.size()) {
    const ssize_t got = ::read(fd, data.data() + n, data.size() - n);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) {
      return absl::InvalidArgumentError(
          absl::StrCat(flag, " ", path, ": cannot read: ", std::strerror(errno)));
    }
    if (got == 0) break;
    n += static_cast<std::size_t>(got);
  }
  if (n > max_bytes) {
    return absl::InvalidArgumentError(
        absl::StrCat(flag, " ", path, ": larger than ", max_bytes, " bytes"));
  }
  data.resize(n);
  if (data.empty()) return absl::InvalidArgumentError(absl::StrCat(flag, " ", path, ": empty file"));
  return data;
}

using Bio = std::unique_ptr<BIO, decltype(&BIO_free)>;
using X509Ptr = std::unique_ptr<X509, decltype(&X509_free)>;
using KeyPtr = std::unique_ptr<EVP_PKEY, decltype(&EVP_PKEY_free)>;

Bio MemBio(const std::string& pem) {
  return Bio(BIO_new_mem_buf(pem.data(), static_cast<int>(pem.size())), &BIO_free);
}

// A passphrase callback that gives none: an encrypted key fails to load
// instead of OpenSSL prompting on the terminal.
int NoPassphrase(char*, int, int, void*) { return 0; }

// ReadCertificates parses every CERTIFICATE block of `pem`; the first one is
// returned (the leaf of a chain), `count` says how many there were.
X509Ptr ReadCertificates(const std::string& pem, int* count) {
  Bio bio = MemBio(pem);
  X509Ptr first(nullptr, &X509_free);
  *count = 0;
  while (bio) {
    X509Ptr cert(PEM_read_bio_X509(bio.get(), nullptr, &NoPassphrase, nullptr), &X509_free);
    if (!cert) break;
    if (!first) first = std::move(cert);
    ++*count;
  }
  // The loop ends on "no more PEM"; leave OpenSSL's thread-local error queue
  // clean for gRPC, which shares it.
  ERR_clear_error();
  return first;
}

absl::Status PemError(const char* flag, const std::string& path, const std::string& what) {
  return absl::InvalidArgumentError(absl::StrCat(flag, " ", path, ": ", what));
}

bool Printable(std::string_view s) {
  for (char c : s) {
    if (c < 0x20 || c > 0x7e) return false;
  }
  return true;
}

std::array<unsigned char, 32> Sha256(std::string_view data) {
  std::array<unsigned char, 32> digest{};
  unsigned int len = 0;
  EVP_Digest(data.data(), data.size(), digest.data(), &len, EVP_sha256(), nullptr);
  return digest;
}

}  // namespace

absl::StatusOr<TlsFiles> LoadTlsFiles(const std::string& cert_file, const std::string& key_file,
                                      const std::string& client_ca_file) {
  TlsFiles files;
  absl::StatusOr<std::string> cert = ReadSmallFile("--tls-cert", cert_file, kMaxPemBytes);
  if (!cert.ok()) return cert.status();
  absl::StatusOr<std::string> key =
      ReadSmallFile("--tls-key", key_file, kMaxPemBytes, Secret::kYes);
  if (!key.ok()) return key.status();
  files.cert_chain = std::move(*cert);
  files.private_key = std::move(*key);

  int certs = 0;
  X509Ptr leaf = ReadCertificates(files.cert_chain, &certs);
  if (!leaf) return PemError("--tls-cert", cert_file, "no PEM certificate in it");
  KeyPtr pkey(nullptr, &EVP_PKEY_free);
  {
    Bio bio = MemBio(files.private_key);
    if (bio) pkey.reset(PEM_read_bio_PrivateKey(bio.get(), nullptr, &NoPassphrase, nullptr));
    ERR_clear_error();
  }
  if (!pkey) {
    return PemError("--tls-key", key_file,
                    "not a PEM private key (an encrypted key is not supported)");
  }
  const bool match = X509_check_private_key(leaf.get(), pkey.get()) == 1;
  ERR_clear_error();
  if (!match) {
    return PemError("--tls-key", key_file,
                    absl::StrCat("does not match the certificate in --tls-cert ", cert_file));
  }

  if (!client_ca_file.empty()) {
    absl::StatusOr<std::string> ca = ReadSmallFile("--tls-client-ca", client_ca_file, kMaxPemBytes);
    if (!ca.ok()) return ca.status();
    files.client_ca = std::move(*ca);
    int cas = 0;
    if (!ReadCertificates(files.client_ca, &cas)) {
      return PemError("--tls-client-ca", client_ca_file, "no PEM certificate in it");
    }
  }
  return files;
}

absl::StatusOr<BearerAuth> BearerAuth::FromFile(const std::string& path) {
  // A little room for the trailing newline(s) trimmed below.
  absl::StatusOr<std::string> data =
      ReadSmallFile("--auth-token-file", path, kMaxTokenBytes + 64, Secret::kYes);
  if (!data.ok()) return data.status();
  const absl::string_view token = absl::StripTrailingAsciiWhitespace(*data);
  absl::StatusOr<BearerAuth> auth = FromToken(std::string_view(token.data(), token.size()));
  if (!auth.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("--auth-token-file ", path, ": ", std::string(auth.status().message())));
  }
  return auth;
}

absl::StatusOr<BearerAuth> BearerAuth::FromToken(std::string_view token) {
  if (token.empty()) return absl::InvalidArgumentError("the token is empty");
  if (token.size() > kMaxTokenBytes) {
    return absl::InvalidArgumentError(
        absl::StrCat("the token is longer than ", kMaxTokenBytes, " bytes"));
  }
  if (!Printable(token)) {
    return absl::InvalidArgumentError(
        "the token has a character a header cannot carry (only printable ASCII)");
  }
  return BearerAuth(Sha256(token));
}

absl::Status BearerAuth::Check(std::optional<std::string_view> authorization) const {
  constexpr std::string_view kScheme = "bearer ";
  if (!authorization || authorization->size() <= kScheme.size() ||
      !absl::StartsWithIgnoreCase(absl::string_view(authorization->data(), kScheme.size()),
                                  absl::string_view(kScheme.data(), kScheme.size()))) {
    return absl::UnauthenticatedError("missing bearer token");
  }
  std::string_view token = authorization->substr(kScheme.size());
  while (!token.empty() && token.front() == ' ') token.remove_prefix(1);
  // Digests of equal size compared without an early exit: the time taken
  // depends on neither the position of the first wrong byte nor the length.
  const Digest got = Sha256(token);
  if (CRYPTO_memcmp(got.data(), digest_.data(), got.size()) != 0) {
    return absl::UnauthenticatedError("invalid bearer token");
  }
  return absl::OkStatus();
}

}  // namespace ogskel::server
