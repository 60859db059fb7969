// tests/support/test_certs.h: throw-away PKI for the TLS tests, made with the
// openssl command at test time (nothing secret is checked in):
//   ca.pem / ca.key              the test CA
//   server.pem / server.key      signed by it, SAN DNS:localhost, IP:127.0.0.1
//   client.pem / client.key      a client certificate signed by it
//   other_ca.pem                 an unrelated CA
//   other_client.pem / .key      a client certificate signed by the other CA
// EC P-256 keys keep generation fast. Shared by the server and client tests.
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "gtest/gtest.h"
#include "support/slurp.h"

namespace ogskel::testing_support {

class TestCerts {
 public:
  // Shared makes the files once per process (ctest runs each test in its own
  // process, in parallel) under the test temp folder and returns them; null,
  // with a test failure, when they cannot be made. Call it from SetUp, not
  // SetUpTestSuite, whose failures gtest reports as skipped tests: a missing
  // openssl must fail every test that needs it.
  static const TestCerts* Shared() {
    static const std::unique_ptr<TestCerts> certs = [] {
      auto c = std::make_unique<TestCerts>();
      if (!c->Make(std::filesystem::path(::testing::TempDir()))) c.reset();
      return c;
    }();
    if (!certs) ADD_FAILURE() << "the test certificates could not be made (see above)";
    return certs.get();
  }

  TestCerts() = default;
  TestCerts(const TestCerts&) = delete;
  TestCerts& operator=(const TestCerts&) = delete;
  ~TestCerts() {
    std::error_code ec;
    if (!dir_.empty()) std::filesystem::remove_all(dir_, ec);
  }

  // Make creates the files in a fresh folder under `parent`, one per process
  // (ctest runs tests in parallel processes); false (with a gtest failure
  // saying how to get openssl) when openssl is missing or fails.
  bool Make(const std::filesystem::path& parent) {
    dir_ = parent / ("ogskel_test_certs_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    if (std::system("command -v openssl >/dev/null 2>&1") != 0) {
      ADD_FAILURE() << "the openssl command is missing: install it with "
                       "`scripts/quickstart.sh setup` (Debian package openssl)";
      return false;
    }
    Write("server.ext",
          "basicConstraints=CA:FALSE\nkeyUsage=critical,digitalSignature\n"
          "extendedKeyUsage=serverAuth\nsubjectAltName=DNS:localhost,IP:127.0.0.1\n");
    Write("client.ext",
          "basicConstraints=CA:FALSE\nkeyUsage=critical,digitalSignature\n"
          "extendedKeyUsage=clientAuth\n");
    return Ca("ca", "ogskel test CA") && Ca("other_ca", "ogskel other CA") &&
           Leaf("server", "localhost", "ca", "server.ext") &&
           Leaf("client", "ogskel test client", "ca", "client.ext") &&
           Leaf("other_client", "ogskel other client", "other_ca", "client.ext");
  }

  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::string Read(const std::string& name) const { return Slurp(dir_ / name); }
  const std::filesystem::path& dir() const { return dir_; }

 private:
  void Write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name, std::ios::binary) << text;
  }

  bool Run(const std::string& args) const {
    const std::string cmd =
        "cd '" + dir_.string() + "' && openssl " + args + " >openssl.log 2>&1";
    if (std::system(cmd.c_str()) == 0) return true;
    ADD_FAILURE() << "openssl " << args << " failed:\n" << Read("openssl.log");
    return false;
  }

  static std::string NewKey() { return "-newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes"; }

  bool Ca(const std::string& name, const std::string& cn) const {
    return Run("req -x509 " + NewKey() + " -keyout " + name + ".key -out " + name +
               ".pem -days 2 -subj '/CN=" + cn +
               "' -addext basicConstraints=critical,CA:TRUE"
               " -addext keyUsage=critical,keyCertSign,cRLSign");
  }

  bool Leaf(const std::string& name, const std::string& cn, const std::string& ca,
            const std::string& ext) const {
    return Run("req " + NewKey() + " -keyout " + name + ".key -out " + name + ".csr -subj '/CN=" +
               cn + "'") &&
           Run("x509 -req -in " + name + ".csr -CA " + ca + ".pem -CAkey " + ca +
               ".key -CAcreateserial -days 2 -extfile " + ext + " -out " + name + ".pem");
  }

  std::filesystem::path dir_;
};

}  // namespace ogskel::testing_support
