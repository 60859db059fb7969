// Security of ogskel-server: the bearer-token check on its own (auth.h), the
// checks of the TLS and token files at start, and end-to-end calls over TLS,
// mutual TLS and with tokens, made with the raw generated stubs. The test PKI
// is generated with openssl at test time (tests/support/test_certs.h).
#include <sys/stat.h>
#include <unistd.h>

#include <fcntl.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <future>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "auth.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "grpc/reflection/v1alpha/reflection.grpc.pb.h"
#include "grpcpp/grpcpp.h"
#include "ogskel/server/server.h"
#include "ogskel/synthetic/shapes.h"
#include "ogskel/v1/convert.h"
#include "ogskel/v1/skeletonizer.grpc.pb.h"
#include "support/gate.h"
#include "support/json_log.h"
#include "support/scan.h"
#include "support/stderr_capture.h"
#include "support/test_certs.h"

namespace ogskel::server {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using testing_support::Gate;
using testing_support::JsonField;
using testing_support::JsonLogLines;
using testing_support::StderrCapture;
using testing_support::TestCerts;

constexpr char kToken[] = "s3cret-T0ken_for.tests~42";
constexpr char kWrongToken[] = "s3cret-T0ken_for.tests~43";

fs::path TestDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  fs::path dir = fs::path(::testing::TempDir()) /
                 (std::string("ogskel_security_") + info->test_suite_name() + "_" + info->name());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string WriteFile(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
  return path.string();
}

// ---- BearerAuth -------------------------------------------------------------

TEST(BearerAuth, AcceptsOnlyTheExactTokenUnderTheBearerScheme) {
  absl::StatusOr<BearerAuth> auth = BearerAuth::FromToken(kToken);
  ASSERT_TRUE(auth.ok()) << auth.status();
  const std::string token = kToken;
  EXPECT_TRUE(auth->Check("Bearer " + token).ok());
  EXPECT_TRUE(auth->Check("bearer " + token).ok());  // the scheme is case-insensitive
  EXPECT_TRUE(auth->Check("BEARER  " + token).ok());

  struct Case {
    std::optional<std::string> header;
    const char* message;
  };
  const std::vector<Case> cases = {
      {std::nullopt, "missing bearer token"},
      {"", "missing bearer token"},
      {"Bearer ", "missing bearer token"},
      {"Basic " + token, "missing bearer token"},
      {token, "missing bearer token"},
      {"Bearer " + std::string(kWrongToken), "invalid bearer token"},  // last byte differs
      {"Bearer " + token.substr(0, token.size() - 1), "invalid bearer token"},  // a prefix
      {"Bearer " + token + "x", "invalid bearer token"},                        // longer
      {"Bearer " + token + " ", "invalid bearer token"},
      {"Bearer x" + token.substr(1), "invalid bearer token"},  // first byte differs
  };
  for (const Case& c : cases) {
    absl::Status s = auth->Check(c.header ? std::optional<std::string_view>(*c.header)
                                          : std::nullopt);
    EXPECT_EQ(s.code(), absl::StatusCode::kUnauthenticated) << c.header.value_or("<none>");
    EXPECT_EQ(s.message(), c.message) << c.header.value_or("<none>");
  }
}

TEST(BearerAuth, TokenFileIsTrimmedAndChecked) {
  const fs::path dir = TestDir();
  absl::StatusOr<BearerAuth> auth =
      BearerAuth::FromFile(WriteFile(dir / "token", std::string(kToken) + " \r\n\n"));
  ASSERT_TRUE(auth.ok()) << auth.status();
  EXPECT_TRUE(auth->Check(std::string("Bearer ") + kToken).ok());
  EXPECT_FALSE(auth->Check(std::string("Bearer ") + kToken + "\n").ok());

  struct Case {
    std::string path;
    const char* message;
  };
  const std::string inner_newline = std::string(kToken) + "\nsecond-line";
  const std::vector<Case> cases = {
      {WriteFile(dir / "empty", ""), "empty file"},
      {WriteFile(dir / "blank", " \n\t\n"), "the token is empty"},
      {WriteFile(dir / "two_lines", inner_newline), "only printable ASCII"},
      {WriteFile(dir / "long", std::string(kMaxTokenBytes + 1, 'a')), "longer than 4096 bytes"},
      {WriteFile(dir / "huge", std::string(kMaxTokenBytes + 100, 'a')), "larger than"},
      {(dir / "missing").string(), "cannot open"},
      {dir.string(), "not a regular file"},  // a directory
      {"/dev/zero", "not a regular file"},
  };
  for (const Case& c : cases) {
    absl::StatusOr<BearerAuth> bad = BearerAuth::FromFile(c.path);
    ASSERT_FALSE(bad.ok()) << c.path;
    EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument) << c.path;
    EXPECT_THAT(bad.status().message(), HasSubstr("--auth-token-file " + c.path + ": "));
    EXPECT_THAT(bad.status().message(), HasSubstr(c.message));
    EXPECT_THAT(bad.status().message(), Not(HasSubstr(kToken)));
  }
}

// ---- Servers over TLS and with tokens ---------------------------------------

class SecureServerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ASSERT_TRUE(ConfigureLogging("off", "text").ok());
  }

  void SetUp() override {
    certs_ = TestCerts::Shared();
    ASSERT_NE(certs_, nullptr);
    dir_ = TestDir();
  }

  void TearDown() override {
    if (server_) server_->Shutdown(std::chrono::seconds(10));
    if (!HasFailure()) fs::remove_all(dir_);
  }

  ServerOptions TlsOptions(bool mutual) const {
    ServerOptions o;
    o.tls_cert_file = certs_->Path("server.pem");
    o.tls_key_file = certs_->Path("server.key");
    if (mutual) o.tls_client_ca_file = certs_->Path("ca.pem");
    return o;
  }

  void StartServer(ServerOptions options) {
    options.address = "127.0.0.1:0";
    options.workers = 1;
    if (!options.skeletonize) options.skeletonize = gate_.Fn();
    auto server = Server::Start(options);
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = std::move(*server);
    target_ = "127.0.0.1:" + std::to_string(server_->port());
  }

  std::shared_ptr<grpc::Channel> Plain() const {
    return grpc::CreateChannel(target_, grpc::InsecureChannelCredentials());
  }
  // Tls trusts `roots` (file names in certs_) and presents `client` (.pem and
  // .key) when not empty. 127.0.0.1 is checked against the server's IP SAN.
  std::shared_ptr<grpc::Channel> Tls(const std::string& roots, const std::string& client = "") {
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = certs_->Read(roots);
    if (!client.empty()) {
      ssl.pem_cert_chain = certs_->Read(client + ".pem");
      ssl.pem_private_key = certs_->Read(client + ".key");
    }
    return grpc::CreateChannel(target_, grpc::SslCredentials(ssl));
  }

  static void Prepare(grpc::ClientContext* ctx, const std::string& authorization) {
    ctx->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    if (!authorization.empty()) ctx->AddMetadata("authorization", authorization);
  }

  static grpc::Status Info(const std::shared_ptr<grpc::Channel>& channel,
                           const std::string& authorization = "") {
    grpc::ClientContext ctx;
    Prepare(&ctx, authorization);
    v1::ServerInfo info;
    return v1::Skeletonizer::NewStub(channel)->GetServerInfo(&ctx, v1::GetServerInfoRequest(),
                                                             &info);
  }

  static grpc::Status Health(const std::shared_ptr<grpc::Channel>& channel) {
    grpc::ClientContext ctx;
    Prepare(&ctx, "");
    grpc::health::v1::HealthCheckRequest request;
    grpc::health::v1::HealthCheckResponse response;
    grpc::Status s = grpc::health::v1::Health::NewStub(channel)->Check(&ctx, request, &response);
    if (s.ok() && response.status() != grpc::health::v1::HealthCheckResponse::SERVING) {
      return grpc::Status(grpc::StatusCode::UNKNOWN, "not SERVING");
    }
    return s;
  }

  // ListServices asks the reflection service for the services it knows.
  static grpc::Status ListServices(const std::shared_ptr<grpc::Channel>& channel,
                                   const std::string& authorization,
                                   std::vector<std::string>* names = nullptr) {
    namespace r = grpc::reflection::v1alpha;
    grpc::ClientContext ctx;
    Prepare(&ctx, authorization);
    auto stream = r::ServerReflection::NewStub(channel)->ServerReflectionInfo(&ctx);
    r::ServerReflectionRequest request;
    request.set_list_services("*");
    stream->Write(request);
    stream->WritesDone();
    r::ServerReflectionResponse response;
    while (stream->Read(&response)) {
      for (const auto& service : response.list_services_response().service()) {
        if (names != nullptr) names->push_back(service.name());
      }
    }
    return stream->Finish();
  }

  // Skeletonize uploads a small tube through the client-streaming method.
  grpc::Status Skeletonize(const std::shared_ptr<grpc::Channel>& channel,
                           const std::string& authorization = "") const {
    grpc::ClientContext ctx;
    Prepare(&ctx, authorization);
    v1::SkeletonizeResponse response;
    auto writer = v1::Skeletonizer::NewStub(channel)->Skeletonize(&ctx, &response);
    v1::SkeletonizeRequest options;
    options.mutable_options()->set_expected_points(small_.size() / 3);
    v1::SkeletonizeRequest points;
    v1::EncodePoints(small_.data(), small_.size() / 3, points.mutable_points());
    if (writer->Write(options)) writer->Write(points);
    writer->WritesDone();
    grpc::Status s = writer->Finish();
    if (s.ok() && response.weights_size() == 0) {
      return grpc::Status(grpc::StatusCode::UNKNOWN, "empty skeleton");
    }
    return s;
  }

  static const TestCerts* certs_;
  fs::path dir_;
  Gate gate_;
  std::unique_ptr<Server> server_;
  std::string target_;
  const std::vector<float> small_ = testing_support::Scan(synthetic::Shape::kTube, 2000, 7);
};

const TestCerts* SecureServerTest::certs_ = nullptr;

TEST_F(SecureServerTest, TlsServesTrustingClientsOnly) {
  StartServer(TlsOptions(false));
  EXPECT_TRUE(Info(Tls("ca.pem")).ok());
  const grpc::Status job = Skeletonize(Tls("ca.pem"));
  EXPECT_TRUE(job.ok()) << job.error_message();
  EXPECT_TRUE(Health(Tls("ca.pem")).ok());
  // A client certificate is not asked for, and not in the way.
  EXPECT_TRUE(Info(Tls("ca.pem", "client")).ok());

  EXPECT_EQ(Info(Plain()).error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(Health(Plain()).error_code(), grpc::StatusCode::UNAVAILABLE);
  // A client trusting another CA refuses the server's certificate.
  EXPECT_EQ(Info(Tls("other_ca.pem")).error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(gate_.Jobs(), 1);
}

TEST_F(SecureServerTest, MutualTlsNeedsAClientCertificateFromTheClientCa) {
  StartServer(TlsOptions(true));
  EXPECT_TRUE(Info(Tls("ca.pem", "client")).ok());
  const grpc::Status job = Skeletonize(Tls("ca.pem", "client"));
  EXPECT_TRUE(job.ok()) << job.error_message();

  EXPECT_EQ(Info(Tls("ca.pem")).error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(Health(Tls("ca.pem")).error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(Info(Tls("ca.pem", "other_client")).error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(Skeletonize(Tls("ca.pem", "other_client")).error_code(),
            grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(Info(Plain()).error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(gate_.Jobs(), 1);
}

TEST_F(SecureServerTest, TokenIsRequiredByEveryServiceCallButNotByHealth) {
  ServerOptions options;
  options.auth_token_file = WriteFile(dir_ / "token", std::string(kToken) + "\n");
  StartServer(options);
  const std::string right = std::string("Bearer ") + kToken;
  const std::string wrong = std::string("Bearer ") + kWrongToken;

  grpc::Status s = Info(Plain());
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(s.error_message(), "missing bearer token");
  s = Info(Plain(), wrong);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(s.error_message(), "invalid bearer token");
  EXPECT_TRUE(Info(Plain(), right).ok());

  s = Skeletonize(Plain());
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(s.error_message(), "missing bearer token");
  s = Skeletonize(Plain(), wrong);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(s.error_message(), "invalid bearer token");
  EXPECT_EQ(gate_.Jobs(), 0);  // refused calls never reach a worker
  s = Skeletonize(Plain(), right);
  EXPECT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(gate_.Jobs(), 1);

  EXPECT_TRUE(Health(Plain()).ok());  // probes need no token
}

TEST_F(SecureServerTest, RefusedCallsAreAnsweredBeforeTheUploadEnds) {
  ServerOptions options;
  options.auth_token_file = WriteFile(dir_ / "token", kToken);
  StartServer(options);
  v1::SkeletonizeRequest request;
  request.mutable_options()->set_expected_points(1000);

  // Client streaming: options written, the upload never closed. Without the
  // early refusal the server would wait for the rest until the deadline.
  {
    grpc::ClientContext ctx;
    Prepare(&ctx, std::string("Bearer ") + kWrongToken);
    v1::SkeletonizeResponse response;
    auto writer = v1::Skeletonizer::NewStub(Plain())->Skeletonize(&ctx, &response);
    writer->Write(request);
    const grpc::Status s = writer->Finish();
    EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAUTHENTICATED) << s.error_message();
  }
  // Bidi streaming: the same, and no event is sent.
  {
    grpc::ClientContext ctx;
    Prepare(&ctx, "");
    auto stream = v1::Skeletonizer::NewStub(Plain())->SkeletonizeStream(&ctx);
    stream->Write(request);
    v1::SkeletonizeEvent event;
    EXPECT_FALSE(stream->Read(&event));
    const grpc::Status s = stream->Finish();
    EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAUTHENTICATED);
    EXPECT_EQ(s.error_message(), "missing bearer token");
  }
  EXPECT_EQ(gate_.Jobs(), 0);
}

TEST_F(SecureServerTest, ReflectionNeedsTheTokenWhenTheServiceDoes) {
  ServerOptions options;
  options.auth_token_file = WriteFile(dir_ / "token", std::string(kToken) + "\n");
  StartServer(options);
  grpc::Status s = ListServices(Plain(), "");
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAUTHENTICATED) << s.error_message();
  EXPECT_EQ(s.error_message(), "missing bearer token");
  s = ListServices(Plain(), std::string("Bearer ") + kWrongToken);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAUTHENTICATED) << s.error_message();
  std::vector<std::string> names;
  s = ListServices(Plain(), std::string("Bearer ") + kToken, &names);
  EXPECT_TRUE(s.ok()) << s.error_message();
  EXPECT_THAT(names, ::testing::Contains("ogskel.v1.Skeletonizer"));
  EXPECT_TRUE(Health(Plain()).ok());  // probes still need no token
}

TEST_F(SecureServerTest, ReflectionCanBeTurnedOff) {
  ServerOptions options;
  options.reflection = false;
  StartServer(options);
  EXPECT_EQ(ListServices(Plain(), "").error_code(), grpc::StatusCode::UNIMPLEMENTED);
  EXPECT_TRUE(Info(Plain()).ok());
}

TEST_F(SecureServerTest, ReflectionDescribesTheServices) {
  namespace r = grpc::reflection::v1alpha;
  StartServer({});
  std::vector<std::string> names;
  ASSERT_TRUE(ListServices(Plain(), "", &names).ok());
  EXPECT_THAT(names, ::testing::UnorderedElementsAre("ogskel.v1.Skeletonizer",
                                                     "grpc.health.v1.Health",
                                                     "grpc.reflection.v1alpha.ServerReflection"));
  // What grpcurl asks next: the file of a symbol (and the files it
  // imports), then an unknown one.
  grpc::ClientContext ctx;
  Prepare(&ctx, "");
  auto stream = r::ServerReflection::NewStub(Plain())->ServerReflectionInfo(&ctx);
  r::ServerReflectionRequest request;
  request.set_file_containing_symbol("ogskel.v1.Skeletonizer.Skeletonize");
  ASSERT_TRUE(stream->Write(request));
  r::ServerReflectionResponse response;
  ASSERT_TRUE(stream->Read(&response));
  EXPECT_EQ(response.original_request().file_containing_symbol(),
            "ogskel.v1.Skeletonizer.Skeletonize");
  ASSERT_GE(response.file_descriptor_response().file_descriptor_proto_size(), 1);
  google::protobuf::FileDescriptorProto file;
  ASSERT_TRUE(file.ParseFromString(response.file_descriptor_response().file_descriptor_proto(0)));
  EXPECT_EQ(file.name(), "ogskel/v1/skeletonizer.proto");
  EXPECT_EQ(file.package(), "ogskel.v1");
  request.set_file_by_filename("no/such.proto");
  ASSERT_TRUE(stream->Write(request));
  ASSERT_TRUE(stream->Read(&response));
  EXPECT_EQ(response.error_response().error_code(), grpc::StatusCode::NOT_FOUND);
  stream->WritesDone();
  EXPECT_FALSE(stream->Read(&response));
  EXPECT_TRUE(stream->Finish().ok());
}

// ---- Bad files at start -----------------------------------------------------

TEST_F(SecureServerTest, OnlyRegularFilesAreReadSoAFifoCannotHangTheStart) {
  const std::string fifo = (dir_ / "fifo").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string cert = certs_->Path("server.pem");
  const std::string key = certs_->Path("server.key");
  struct Case {
    std::string flag;
    ServerOptions options;
  };
  std::vector<Case> cases(4);
  cases[0].flag = "--auth-token-file";
  cases[0].options.auth_token_file = fifo;
  cases[1].flag = "--tls-cert";
  cases[1].options.tls_cert_file = fifo;
  cases[1].options.tls_key_file = key;
  cases[2].flag = "--tls-key";
  cases[2].options.tls_cert_file = cert;
  cases[2].options.tls_key_file = fifo;
  cases[3].flag = "--tls-client-ca";
  cases[3].options = TlsOptions(true);
  cases[3].options.tls_client_ca_file = fifo;
  for (Case& c : cases) {
    SCOPED_TRACE(c.flag);
    c.options.address = "127.0.0.1:0";
    auto start = std::async(std::launch::async, [&] { return Server::Start(c.options); });
    if (start.wait_for(std::chrono::seconds(30)) != std::future_status::ready) {
      // Blocked in open(): give it a writer that closes at once, so the
      // test can end.
      const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
      if (fd >= 0) ::close(fd);
      ADD_FAILURE() << "Server::Start blocked on " << c.flag << " " << fifo;
    }
    absl::StatusOr<std::unique_ptr<Server>> s = start.get();
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(s.status().message(), HasSubstr(c.flag + " " + fifo + ": not a regular file"));
  }
}

TEST_F(SecureServerTest, AKeyOrTokenFileOthersCanReadIsWarnedAbout) {
  const fs::path key = dir_ / "server.key";
  fs::copy_file(certs_->Path("server.key"), key);
  const fs::path token = dir_ / "token";
  WriteFile(token, kToken);
  ServerOptions options = TlsOptions(false);
  options.tls_key_file = key.string();
  options.auth_token_file = token.string();
  auto start_and_log = [&](fs::perms mode) {
    fs::permissions(key, mode);
    fs::permissions(token, mode);
    StderrCapture capture(dir_ / "server.log");
    EXPECT_TRUE(ConfigureLogging("info", "json").ok());
    StartServer(options);
    server_->Shutdown(std::chrono::seconds(10));
    server_.reset();
    std::string log = capture.Stop();
    EXPECT_TRUE(ConfigureLogging("off", "text").ok());
    return log;
  };
  const std::string loose = start_and_log(fs::perms::owner_read | fs::perms::owner_write |
                                          fs::perms::group_read | fs::perms::others_read);
  std::vector<std::string> warned;
  for (const std::string& line : JsonLogLines(loose, "insecure_file")) {
    EXPECT_EQ(JsonField(line, "level"), "warning") << line;
    EXPECT_EQ(JsonField(line, "mode"), "0644") << line;
    warned.push_back(JsonField(line, "flag") + " " + JsonField(line, "file"));
  }
  EXPECT_THAT(warned, ::testing::UnorderedElementsAre("--tls-key " + key.string(),
                                                      "--auth-token-file " + token.string()))
      << loose;
  EXPECT_THAT(loose, Not(HasSubstr(kToken)));
  // Owner-only (or group-readable, as Kubernetes mounts Secrets): no warning.
  const std::string tight = start_and_log(fs::perms::owner_read | fs::perms::group_read);
  EXPECT_THAT(JsonLogLines(tight, "insecure_file"), ::testing::IsEmpty()) << tight;
  EXPECT_THAT(JsonLogLines(tight, "start"), ::testing::SizeIs(1)) << tight;
}

TEST_F(SecureServerTest, BadFilesAreClearErrorsNamingFlagAndFile) {
  const std::string cert = certs_->Path("server.pem");
  const std::string key = certs_->Path("server.key");
  const std::string ca = certs_->Path("ca.pem");
  const std::string empty = WriteFile(dir_ / "empty.pem", "");
  const std::string garbage = WriteFile(dir_ / "garbage.pem", "-----BEGIN CERTIFICATE-----\nnope\n");
  const std::string missing = (dir_ / "missing.pem").string();
  const std::string client_key = certs_->Path("client.key");
  // Encrypted copy of the server key: must fail, not prompt for a passphrase.
  const std::string encrypted = (dir_ / "encrypted.key").string();
  ASSERT_EQ(std::system(("openssl pkey -in '" + key + "' -aes256 -passout pass:pw -out '" +
                         encrypted + "' 2>/dev/null")
                            .c_str()),
            0);

  struct Case {
    std::string cert, key, client_ca;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {missing, key, "", "--tls-cert " + missing + ": cannot open: No such file"},
      {empty, key, "", "--tls-cert " + empty + ": empty file"},
      {garbage, key, "", "--tls-cert " + garbage + ": no PEM certificate in it"},
      {key, key, "", "--tls-cert " + key + ": no PEM certificate in it"},
      {cert, missing, "", "--tls-key " + missing + ": cannot open"},
      {cert, empty, "", "--tls-key " + empty + ": empty file"},
      {cert, cert, "", "--tls-key " + cert + ": not a PEM private key"},
      {cert, encrypted, "", "--tls-key " + encrypted + ": not a PEM private key"},
      {cert, client_key, "",
       "--tls-key " + client_key + ": does not match the certificate in --tls-cert " + cert},
      {cert, key, missing, "--tls-client-ca " + missing + ": cannot open"},
      {cert, key, empty, "--tls-client-ca " + empty + ": empty file"},
      {cert, key, key, "--tls-client-ca " + key + ": no PEM certificate in it"},
  };
  // Lines of the keys (base64 body) must never show up in a message.
  const std::string key_line = certs_->Read("server.key").substr(28, 40);
  const std::string client_key_line = certs_->Read("client.key").substr(28, 40);
  for (const Case& c : cases) {
    ServerOptions o;
    o.address = "127.0.0.1:0";
    o.tls_cert_file = c.cert;
    o.tls_key_file = c.key;
    o.tls_client_ca_file = c.client_ca;
    absl::StatusOr<std::unique_ptr<Server>> s = Server::Start(o);
    ASSERT_FALSE(s.ok()) << c.expected;
    EXPECT_EQ(s.status().code(), absl::StatusCode::kInvalidArgument) << c.expected;
    EXPECT_THAT(s.status().message(), HasSubstr(c.expected));
    EXPECT_THAT(s.status().message(), Not(HasSubstr(key_line)));
    EXPECT_THAT(s.status().message(), Not(HasSubstr(client_key_line)));
  }

  ServerOptions o;
  o.address = "127.0.0.1:0";
  o.auth_token_file = empty;
  absl::StatusOr<std::unique_ptr<Server>> s = Server::Start(o);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(s.status().message(), HasSubstr("--auth-token-file " + empty + ": empty file"));
}

// ---- Secrets stay out of the log ---------------------------------------------

TEST_F(SecureServerTest, TokenAndKeyNeverReachTheLog) {
  ServerOptions options = TlsOptions(true);
  options.auth_token_file = WriteFile(dir_ / "token", std::string(kToken) + "\n");
  std::string log;
  {
    StderrCapture capture(dir_ / "server.log");
    ASSERT_TRUE(ConfigureLogging("debug", "json").ok());
    StartServer(options);
    const auto channel = Tls("ca.pem", "client");
    EXPECT_EQ(Info(channel).error_code(), grpc::StatusCode::UNAUTHENTICATED);
    EXPECT_EQ(Info(channel, std::string("Bearer ") + kWrongToken).error_code(),
              grpc::StatusCode::UNAUTHENTICATED);
    EXPECT_EQ(Skeletonize(channel, std::string("Bearer ") + kWrongToken).error_code(),
              grpc::StatusCode::UNAUTHENTICATED);
    EXPECT_TRUE(Skeletonize(channel, std::string("Bearer ") + kToken).ok());
    server_->Shutdown(std::chrono::seconds(10));
    server_.reset();
    log = capture.Stop();
  }
  ASSERT_TRUE(ConfigureLogging("off", "text").ok());
  // The log was captured: the start line says what is on, the refusals are
  // there with their reason.
  EXPECT_THAT(log, HasSubstr(R"("tls":true,"mtls":true,"auth":true)"));
  EXPECT_THAT(log, HasSubstr(R"("event":"auth","method":"GetServerInfo")"));
  EXPECT_THAT(log, HasSubstr(R"("message":"missing bearer token")"));
  EXPECT_THAT(log, HasSubstr(R"("event":"auth","method":"Skeletonize")"));
  EXPECT_THAT(log, HasSubstr(R"("message":"invalid bearer token")"));
  EXPECT_THAT(log, HasSubstr(R"("event":"job")"));
  // ... and no secret.
  EXPECT_THAT(log, Not(HasSubstr(kToken)));
  EXPECT_THAT(log, Not(HasSubstr(kWrongToken)));
  EXPECT_THAT(log, Not(HasSubstr("s3cret")));
  EXPECT_THAT(log, Not(HasSubstr(certs_->Read("server.key").substr(28, 40))));
  EXPECT_THAT(log, Not(HasSubstr("PRIVATE KEY")));
}

TEST_F(SecureServerTest, RepeatedAuthWarningsAreRateLimitedWithACountOfTheSuppressed) {
  ServerOptions options;
  options.auth_token_file = WriteFile(dir_ / "token", kToken);
  StderrCapture capture(dir_ / "server.log");
  ASSERT_TRUE(ConfigureLogging("info", "json").ok());
  StartServer(options);
  constexpr int kCalls = 5000;
  const auto channel = Plain();
  for (int i = 0; i < kCalls; ++i) {
    ASSERT_EQ(Info(channel).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  }
  // Another reason is another kind of warning: not hidden by the first.
  EXPECT_EQ(Info(channel, std::string("Bearer ") + kWrongToken).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  server_->Shutdown(std::chrono::seconds(10));  // reports what is still held back
  server_.reset();
  const std::string log = capture.Stop();
  ASSERT_TRUE(ConfigureLogging("off", "text").ok());

  int lines = 0, suppressed = 0, wrong = 0;
  for (const std::string& line : JsonLogLines(log, "auth")) {
    if (JsonField(line, "message") == "invalid bearer token") {
      ++wrong;
      continue;
    }
    EXPECT_EQ(JsonField(line, "message"), "missing bearer token") << line;
    ++lines;
    suppressed += std::atoi(JsonField(line, "suppressed").c_str());
  }
  for (const std::string& line : JsonLogLines(log, "log_suppressed")) {
    if (JsonField(line, "of") == "auth missing bearer token") {
      suppressed += std::atoi(JsonField(line, "count").c_str());
    }
  }
  EXPECT_EQ(wrong, 1);
  EXPECT_EQ(lines + suppressed, kCalls) << "every refusal is logged or counted";
  // A few lines per 10 s window, however long the calls took: far fewer
  // than the calls.
  EXPECT_LE(lines, kCalls / 20);
  EXPECT_GE(suppressed, kCalls / 2);
}

}  // namespace
}  // namespace ogskel::server
