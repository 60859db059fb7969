// tests/cli/cli_fixture.h: a fresh folder per test and `ogskel ARGS` run in it.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

#include "gtest/gtest.h"
#include "support/run_cli.h"

namespace ogskel::cli {

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::path(::testing::TempDir()) /
           (std::string("ogskel_cli_") + info->test_suite_name() + "_" + info->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) std::filesystem::remove_all(dir_);
  }
  // Runs `ogskel ARGS` (a shell word list, relative paths are in dir_).
  testing_support::CliResult Run(const std::string& args) { return testing_support::RunCli(dir_, args); }
  // Runs a shell command line in dir_ (for ulimit, pipes); $OGSKEL is the binary.
  testing_support::CliResult Shell(const std::string& line) {
    const std::string cmd = "cd '" + dir_.string() + "' && OGSKEL='" OGSKEL_BIN_DIR "/ogskel' bash -c '" +
                            line + "' >stdout.txt 2>stderr.txt </dev/null";
    const int status = std::system(cmd.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, testing_support::Slurp(dir_ / "stdout.txt"),
            testing_support::Slurp(dir_ / "stderr.txt")};
  }
  void Write(const std::string& name, const std::string& bytes) {
    std::ofstream(dir_ / name, std::ios::binary) << bytes;
  }
  std::string Read(const std::string& name) { return testing_support::Slurp(dir_ / name); }
  std::filesystem::path dir_;
};

}  // namespace ogskel::cli
