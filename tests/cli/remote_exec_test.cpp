// `ogskel` without the gRPC client: the remote commands run in ogskel-remote
// (client/cli/remote_exec.h), local ones need nothing but ogskel.
#include <filesystem>
#include <string>

#include "cli_fixture.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace ogskel::cli {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

using RemoteExec = Cli;

// The dynamic loader lists what a binary loads (as ldd does) and exits.
TEST_F(RemoteExec, OnlyOgskelRemoteLoadsTheGrpcStack) {
  testing_support::CliResult r = Shell("LD_TRACE_LOADED_OBJECTS=1 \"$OGSKEL\"");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("libc.so"));
  EXPECT_THAT(r.out, Not(HasSubstr("libgrpc")));
  EXPECT_THAT(r.out, Not(HasSubstr("libprotobuf")));
  EXPECT_THAT(r.out, Not(HasSubstr("libssl")));
  r = Shell("LD_TRACE_LOADED_OBJECTS=1 \"$OGSKEL\"-remote");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("libgrpc++"));
}

TEST_F(RemoteExec, ArgumentsExitCodesAndHelpComeThrough) {
  // ogskel's own copy of the help text is ogskel-remote's.
  testing_support::CliResult local = Run("help health");
  testing_support::CliResult remote = Run("health --help");
  ASSERT_EQ(local.code, 0);
  ASSERT_EQ(remote.code, 0) << remote.err;
  EXPECT_EQ(local.out, remote.out);
  EXPECT_EQ(Run("help server-info").out, Run("server-info -h").out);
  // Usage errors of the remote commands are ogskel-remote's, with exit code 2.
  testing_support::CliResult r = Run("health");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "ogskel: missing --server ADDR\nTry 'ogskel health --help'.\n");
  r = Run("skeletonize a.ply --server 127.0.0.1:1 --max-attempts x");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--max-attempts"));
  // Nothing listens on port 1: the client's own error, exit code 1.
  r = Run("health --server 127.0.0.1:1 --timeout 2");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("127.0.0.1:1"));
  EXPECT_THAT(r.err, Not(HasSubstr("ogskel-remote")));
}

TEST_F(RemoteExec, ALinkToOgskelFindsOgskelRemoteBesideTheRealFile) {
  fs::create_symlink(fs::path(OGSKEL_BIN_DIR) / "ogskel", dir_ / "linked-ogskel");
  testing_support::CliResult r = Shell("./linked-ogskel health --help");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("Usage: ogskel health"));
}

TEST_F(RemoteExec, WithoutOgskelRemoteLocalRunsWorkAndRemoteOnesSaySo) {
  fs::create_directories(dir_ / "alone");
  fs::copy_file(fs::path(OGSKEL_BIN_DIR) / "ogskel", dir_ / "alone" / "ogskel");
  testing_support::CliResult r = Shell(
      "alone/ogskel generate tube -o tube.ply --points 2000 --quiet && "
      "alone/ogskel skeletonize tube.ply -o tube.json --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "tube.json"));
  const std::string missing = (dir_ / "alone" / "ogskel-remote").string() + ": No such file or directory";
  r = Shell("alone/ogskel skeletonize tube.ply -o remote.json --server 127.0.0.1:1");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr(missing));
  EXPECT_FALSE(fs::exists(dir_ / "remote.json"));
  for (const char* command : {"health", "server-info"}) {
    r = Shell(std::string("alone/ogskel ") + command + " --server 127.0.0.1:1");
    EXPECT_EQ(r.code, 1) << command;
    EXPECT_THAT(r.err, HasSubstr(missing)) << command;
  }
  // What needs no service still answers.
  r = Shell("alone/ogskel help health");
  EXPECT_EQ(r.code, 0);
}

}  // namespace
}  // namespace ogskel::cli
