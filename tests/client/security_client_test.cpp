// ogskel::Client and the CLI against in-process servers with TLS, mutual TLS
// and bearer tokens; the PKI is made with openssl at test time
// (tests/support/test_certs.h).
#include <sys/stat.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ogskel/client/client.h"
#include "ogskel/server/server.h"
#include "ogskel/synthetic/shapes.h"
#include "support/gate.h"
#include "support/run_cli.h"
#include "support/scan.h"
#include "support/test_certs.h"

namespace ogskel {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using server::Server;
using server::ServerOptions;
using testing_support::Gate;
using testing_support::Slurp;
using testing_support::TestCerts;

constexpr char kToken[] = "client-side-T0ken.9";

std::string WriteFile(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
  return path.string();
}

class SecureClientTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ASSERT_TRUE(server::ConfigureLogging("off", "text").ok());
  }

  void SetUp() override {
    certs_ = TestCerts::Shared();
    ASSERT_NE(certs_, nullptr);
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) / (std::string("ogskel_secure_client_") + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    token_file_ = WriteFile(dir_ / "token", std::string(kToken) + "\n");
  }

  void TearDown() override {
    gate_.Release();
    if (server_) server_->Shutdown(std::chrono::seconds(10));
    if (!HasFailure()) fs::remove_all(dir_);
  }

  // StartServer: TLS when `tls`, mutual TLS when `mutual`, the token when
  // `token`.
  void StartServer(bool tls, bool mutual, bool token, ServerOptions o = {}) {
    o.address = "127.0.0.1:0";
    if (o.workers == 0) o.workers = 2;
    o.skeletonize = gate_.Fn();
    if (tls) {
      o.tls_cert_file = certs_->Path("server.pem");
      o.tls_key_file = certs_->Path("server.key");
    }
    if (mutual) o.tls_client_ca_file = certs_->Path("ca.pem");
    if (token) o.auth_token_file = token_file_;
    auto s = Server::Start(o);
    ASSERT_TRUE(s.ok()) << s.status();
    server_ = std::move(*s);
    address_ = "127.0.0.1:" + std::to_string(server_->port());
  }

  static ClientOptions Trusting(const std::string& ca, const std::string& client = "") {
    ClientOptions o;
    o.tls_ca_file = certs_->Path(ca);
    if (!client.empty()) {
      o.tls_cert_file = certs_->Path(client + ".pem");
      o.tls_key_file = certs_->Path(client + ".key");
    }
    return o;
  }

  // Job runs one small job with one attempt (a failed handshake is
  // UNAVAILABLE, which would otherwise be retried until the deadline).
  absl::Status Job(const ClientOptions& options, int* retries = nullptr) {
    auto client = Client::Create(address_, options);
    if (!client.ok()) return client.status();
    CallOptions call;
    call.timeout = std::chrono::seconds(30);
    call.retry.max_attempts = retries != nullptr ? 5 : 1;
    call.on_retry = [retries](const absl::Status&, int, std::chrono::milliseconds) {
      if (retries != nullptr) ++*retries;
    };
    absl::StatusOr<Skeleton> s = (*client)->Skeletonize({small_.data(), small_.size() / 3}, {}, call);
    if (s.ok() && s->nodes.empty()) return absl::InternalError("empty skeleton");
    return s.status();
  }

  absl::Status Health(const ClientOptions& options) {
    auto client = Client::Create(address_, options);
    if (!client.ok()) return client.status();
    CallOptions call;
    call.timeout = std::chrono::seconds(30);
    absl::StatusOr<HealthStatus> h = (*client)->CheckHealth("", call);
    if (h.ok() && *h != HealthStatus::kServing) return absl::UnknownError("not SERVING");
    return h.status();
  }

  absl::Status Info(const ClientOptions& options) {
    auto client = Client::Create(address_, options);
    if (!client.ok()) return client.status();
    CallOptions call;
    call.timeout = std::chrono::seconds(30);
    return (*client)->GetServerInfo(call).status();
  }

  static const TestCerts* certs_;
  fs::path dir_;
  std::string token_file_;
  Gate gate_;
  std::unique_ptr<Server> server_;
  std::string address_;
  const std::vector<float> small_ = testing_support::Scan(synthetic::Shape::kTube, 2000, 7);
};

const TestCerts* SecureClientTest::certs_ = nullptr;

TEST_F(SecureClientTest, TlsWorksOnlyWithTheRightRootsAndName) {
  StartServer(true, false, false);
  EXPECT_TRUE(Job(Trusting("ca.pem")).ok());
  EXPECT_TRUE(Health(Trusting("ca.pem")).ok());
  ClientOptions named = Trusting("ca.pem");
  named.tls_server_name = "localhost";  // the certificate's DNS name
  EXPECT_TRUE(Job(named).ok());

  EXPECT_EQ(Job({}).code(), absl::StatusCode::kUnavailable);  // plaintext
  EXPECT_EQ(Job(Trusting("other_ca.pem")).code(), absl::StatusCode::kUnavailable);
  ClientOptions system_roots;
  system_roots.tls = true;  // the system's roots do not hold the test CA
  EXPECT_EQ(Job(system_roots).code(), absl::StatusCode::kUnavailable);
  ClientOptions wrong_name = Trusting("ca.pem");
  wrong_name.tls_server_name = "not-the-server.example";
  EXPECT_EQ(Job(wrong_name).code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ(gate_.Jobs(), 2);
}

TEST_F(SecureClientTest, MutualTlsNeedsTheClientCertificate) {
  StartServer(true, true, false);
  EXPECT_TRUE(Job(Trusting("ca.pem", "client")).ok());
  EXPECT_TRUE(Info(Trusting("ca.pem", "client")).ok());
  EXPECT_EQ(Job(Trusting("ca.pem")).code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ(Job(Trusting("ca.pem", "other_client")).code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ(gate_.Jobs(), 1);
}

TEST_F(SecureClientTest, TokenIsSentAndUnauthenticatedIsNeverRetried) {
  StartServer(true, true, true);
  ClientOptions none = Trusting("ca.pem", "client");
  ClientOptions wrong = none;
  wrong.auth_token = "client-side-T0ken.8";
  ClientOptions right = none;
  right.auth_token_file = token_file_;
  ClientOptions inline_token = none;
  inline_token.auth_token = kToken;

  int retries = 0;
  absl::Status s = Job(none, &retries);
  EXPECT_EQ(s.code(), absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(s.message(), "missing bearer token");
  s = Job(wrong, &retries);
  EXPECT_EQ(s.code(), absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(s.message(), "invalid bearer token");
  EXPECT_EQ(retries, 0);  // 5 attempts allowed, one made
  EXPECT_EQ(Info(none).code(), absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(gate_.Jobs(), 0);

  EXPECT_TRUE(Job(right, &retries).ok());
  EXPECT_TRUE(Job(inline_token).ok());
  EXPECT_TRUE(Info(right).ok());
  EXPECT_TRUE(Health(none).ok());  // health needs no token
  EXPECT_EQ(retries, 0);
  EXPECT_EQ(gate_.Jobs(), 2);
}

TEST_F(SecureClientTest, RetriesCarryTheToken) {
  // One worker, no queue: a second job is refused with RESOURCE_EXHAUSTED and
  // retried; the retry must authenticate like the first attempt.
  ServerOptions o;
  o.workers = 1;
  o.queue_depth = 0;
  StartServer(false, false, true, o);
  ClientOptions options;
  options.auth_token = kToken;
  auto client = Client::Create(address_, options);
  ASSERT_TRUE(client.ok()) << client.status();
  gate_.block = 1;
  auto held = (*client)->SkeletonizeAsync({small_.data(), small_.size() / 3}, {});
  gate_.WaitStarted(1);

  std::atomic<int> retries{0};
  CallOptions call;
  call.timeout = std::chrono::seconds(60);
  // Retries until the deadline (the default): how long the held job takes
  // once released depends on the build (ASan) and the machine, so a fixed
  // number of quick attempts would race it.
  call.retry.max_attempts = 0;
  call.retry.max_pushback = std::chrono::milliseconds(10);
  call.on_retry = [&](const absl::Status& s, int, std::chrono::milliseconds) {
    EXPECT_EQ(s.code(), absl::StatusCode::kResourceExhausted) << s;
    ++retries;
    gate_.Release();
  };
  auto r = (*client)->Skeletonize({small_.data(), small_.size() / 3}, {}, call);
  EXPECT_TRUE(r.ok()) << r.status();
  EXPECT_GE(retries.load(), 1);
  EXPECT_TRUE(held.get().ok());
}

TEST_F(SecureClientTest, BadFilesAreClearErrorsNamingTheFile) {
  const std::string empty = WriteFile(dir_ / "empty.pem", "");
  const std::string missing = (dir_ / "missing.pem").string();
  const std::string blank_token = WriteFile(dir_ / "blank_token", "\n\n");
  const std::string binary_token = WriteFile(dir_ / "binary_token", std::string("ab\x01" "cd"));
  const std::string ca = certs_->Path("ca.pem");
  const std::string cert = certs_->Path("client.pem");
  const std::string key = certs_->Path("client.key");

  struct Case {
    ClientOptions options;
    std::string expected;
  };
  std::vector<Case> cases;
  auto add = [&](auto set, std::string expected) {
    ClientOptions o;
    set(o);
    cases.push_back({o, std::move(expected)});
  };
  add([&](ClientOptions& o) { o.tls_ca_file = missing; },
      "TLS CA file " + missing + ": cannot open: No such file");
  add([&](ClientOptions& o) { o.tls_ca_file = empty; }, "TLS CA file " + empty + ": empty file");
  add([&](ClientOptions& o) { o.tls_ca_file = key; },
      "TLS CA file " + key + ": no PEM certificate in it");
  add([&](ClientOptions& o) { o.tls_ca_file = dir_.string(); },
      "TLS CA file " + dir_.string() + ": not a regular file");
  add([&](ClientOptions& o) { o.tls_cert_file = cert; },
      "client certificate and key files must be given together");
  add([&](ClientOptions& o) { o.tls_key_file = key; },
      "client certificate and key files must be given together");
  add([&](ClientOptions& o) { o.tls_cert_file = key; o.tls_key_file = key; },
      "TLS client certificate file " + key + ": no PEM certificate in it");
  add([&](ClientOptions& o) { o.tls_cert_file = cert; o.tls_key_file = cert; },
      "TLS client key file " + cert + ": no PEM private key in it");
  add([&](ClientOptions& o) { o.tls_ca_file = ca; o.tls_cert_file = cert; o.tls_key_file = missing; },
      "TLS client key file " + missing + ": cannot open");
  add([&](ClientOptions& o) { o.auth_token_file = missing; }, "token file " + missing + ": cannot open");
  add([&](ClientOptions& o) { o.auth_token_file = empty; }, "token file " + empty + ": empty file");
  add([&](ClientOptions& o) { o.auth_token_file = blank_token; },
      "token file " + blank_token + ": the token is empty");
  add([&](ClientOptions& o) { o.auth_token_file = binary_token; },
      "token file " + binary_token + ": the token has a character a header cannot carry");
  add([&](ClientOptions& o) { o.auth_token = "a\nb"; }, "the token has a character");
  add([&](ClientOptions& o) { o.auth_token = kToken; o.auth_token_file = token_file_; },
      "auth_token or auth_token_file, not both");

  const std::string key_line = Slurp(key).substr(28, 40);
  for (const Case& c : cases) {
    auto client = Client::Create("127.0.0.1:1", c.options);
    ASSERT_FALSE(client.ok()) << c.expected;
    EXPECT_EQ(client.status().code(), absl::StatusCode::kInvalidArgument) << c.expected;
    EXPECT_THAT(client.status().message(), HasSubstr(c.expected));
    EXPECT_THAT(client.status().message(), Not(HasSubstr(key_line)));
    EXPECT_THAT(client.status().message(), Not(HasSubstr(kToken)));
  }
}

TEST_F(SecureClientTest, AFifoAsTokenOrPemFileIsRefusedInsteadOfBlocking) {
  const std::string fifo = (dir_ / "fifo").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (int which = 0; which < 2; ++which) {
    ClientOptions o;
    (which == 0 ? o.auth_token_file : o.tls_ca_file) = fifo;
    auto create = std::async(std::launch::async, [&] { return Client::Create("127.0.0.1:1", o); });
    if (create.wait_for(std::chrono::seconds(30)) != std::future_status::ready) {
      // Blocked in open(): a writer that closes at once lets it go.
      const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
      if (fd >= 0) ::close(fd);
      ADD_FAILURE() << "Client::Create blocked on " << fifo;
    }
    auto client = create.get();
    ASSERT_FALSE(client.ok());
    EXPECT_EQ(client.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(client.status().message(), HasSubstr(fifo + ": not a regular file"));
  }
}

// ---- The CLI ------------------------------------------------------------------

class SecureCliTest : public SecureClientTest {
 protected:
  using Result = testing_support::CliResult;
  Result Run(const std::string& args) { return testing_support::RunCli(dir_, args); }
  std::string Tls() const { return " --tls-ca '" + certs_->Path("ca.pem") + "'"; }
  std::string Mtls() const {
    return Tls() + " --tls-cert '" + certs_->Path("client.pem") + "' --tls-key '" +
           certs_->Path("client.key") + "'";
  }
};

TEST_F(SecureCliTest, HealthAndServerInfoOverMutualTlsWithToken) {
  StartServer(true, true, true);
  Result h = Run("health --server " + address_ + Mtls());
  EXPECT_EQ(h.code, 0) << h.err;
  EXPECT_THAT(h.out, HasSubstr("SERVING"));
  Result i = Run("server-info --server " + address_ + Mtls() + " --auth-token-file token");
  EXPECT_EQ(i.code, 0) << i.err;
  EXPECT_THAT(i.out, HasSubstr("workers:             2"));

  Result no_token = Run("server-info --server " + address_ + Mtls());
  EXPECT_EQ(no_token.code, 1);
  EXPECT_THAT(no_token.err, HasSubstr("UNAUTHENTICATED: missing bearer token (the server needs "
                                      "a token: pass --auth-token-file FILE)"));
  Result no_cert = Run("health --server " + address_ + Tls() + " --timeout 5");
  EXPECT_EQ(no_cert.code, 1);
  EXPECT_THAT(no_cert.err, HasSubstr("not reachable"));
  Result plain = Run("health --server " + address_ + " --timeout 5");
  EXPECT_EQ(plain.code, 1);
  EXPECT_THAT(plain.err, HasSubstr("not reachable"));
}

TEST_F(SecureCliTest, SkeletonizeWithTokenOverTls) {
  StartServer(true, false, true);
  ASSERT_EQ(Run("generate tube -o x.ply --points 3000").code, 0);
  Result ok = Run("skeletonize x.ply -o remote.json --server " + address_ + Tls() +
                  " --auth-token-file token");
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_THAT(ok.err, HasSubstr("x.ply: 3000 points -> "));
  EXPECT_FALSE(Slurp(dir_ / "remote.json").empty());

  Result missing = Run("skeletonize x.ply -o a.json --server " + address_ + Tls());
  EXPECT_EQ(missing.code, 1);
  EXPECT_THAT(missing.err, HasSubstr("x.ply: missing bearer token (the server needs a token: "
                                     "pass --auth-token-file FILE)"));
  WriteFile(dir_ / "wrong", "not-the-token\n");
  Result wrong = Run("skeletonize x.ply -o b.json --server " + address_ + Tls() +
                     " --auth-token-file wrong");
  EXPECT_EQ(wrong.code, 1);
  EXPECT_THAT(wrong.err, HasSubstr("x.ply: invalid bearer token (the server refused the token: "
                                   "check --auth-token-file)"));
  EXPECT_THAT(wrong.err, Not(HasSubstr("not-the-token")));
  EXPECT_FALSE(fs::exists(dir_ / "a.json"));
  EXPECT_FALSE(fs::exists(dir_ / "b.json"));
  EXPECT_EQ(gate_.Jobs(), 1);
}

TEST_F(SecureCliTest, BadSecurityOptionsAreUsageErrors) {
  Result local = Run("skeletonize x.ply --tls");
  EXPECT_EQ(local.code, 2);
  EXPECT_THAT(local.err, HasSubstr("--tls, --tls-* and --auth-token-file need --server"));
  Result missing_ca = Run("health --server 127.0.0.1:1 --tls-ca nothing.pem");
  EXPECT_EQ(missing_ca.code, 2);
  EXPECT_THAT(missing_ca.err, HasSubstr("TLS CA file nothing.pem: cannot open"));
  Result half = Run("server-info --server 127.0.0.1:1 --tls-cert '" + certs_->Path("client.pem") + "'");
  EXPECT_EQ(half.code, 2);
  EXPECT_THAT(half.err, HasSubstr("must be given together"));
  for (const char* cmd : {"skeletonize", "health", "server-info"}) {
    Result help = Run(std::string(cmd) + " --help");
    EXPECT_EQ(help.code, 0) << cmd;
    for (const char* flag : {"--tls ", "--tls-ca FILE", "--tls-cert FILE", "--tls-key FILE",
                             "--tls-server-name NAME", "--auth-token-file FILE"}) {
      EXPECT_THAT(help.out, HasSubstr(flag)) << cmd;
    }
  }
}

// The ogskel-server binary passes the flags through and exits 1 with the
// message on a bad file (and no key bytes in it).
TEST_F(SecureCliTest, ServerBinaryRefusesABadKeyFileClearly) {
  const std::string cmd = "'" OGSKEL_BIN_DIR "/ogskel-server' --address=127.0.0.1:0 --tls-cert='" +
                          certs_->Path("server.pem") + "' --tls-key='" + certs_->Path("client.key") +
                          "' >'" + (dir_ / "server.out").string() + "' 2>'" +
                          (dir_ / "server.err").string() + "' </dev/null";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  const std::string err = Slurp(dir_ / "server.err");
  EXPECT_THAT(err, HasSubstr("ogskel-server: --tls-key " + certs_->Path("client.key") +
                             ": does not match the certificate in --tls-cert " +
                             certs_->Path("server.pem")));
  EXPECT_THAT(err, Not(HasSubstr(Slurp(certs_->Path("client.key")).substr(28, 40))));

  // The same through the environment (OGSKEL_AUTH_TOKEN_FILE), an empty file.
  const std::string empty = WriteFile(dir_ / "empty_token", "");
  const std::string env_cmd = "OGSKEL_AUTH_TOKEN_FILE='" + empty + "' '" OGSKEL_BIN_DIR
                              "/ogskel-server' --address=127.0.0.1:0 2>'" +
                              (dir_ / "env.err").string() + "' </dev/null";
  const int env_status = std::system(env_cmd.c_str());
  ASSERT_TRUE(WIFEXITED(env_status));
  EXPECT_EQ(WEXITSTATUS(env_status), 1);
  EXPECT_THAT(Slurp(dir_ / "env.err"), HasSubstr("--auth-token-file " + empty + ": empty file"));
}

}  // namespace
}  // namespace ogskel
