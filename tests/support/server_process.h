// tests/support/server_process.h: the real ogskel-server binary as a child
// process for end-to-end tests (client, replicas, soak): started on a port
// of its own choosing (--address=127.0.0.1:0; the port is read from its JSON
// start log line, so no free-port race), its log kept in a file to inspect,
// and stopped with SIGTERM or SIGKILL.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "gtest/gtest.h"
#include "ogskel/client/client.h"
#include "support/json_log.h"
#include "support/slurp.h"

namespace ogskel::testing_support {

// ServerProcess runs OGSKEL_BIN_DIR/ogskel-server with `flags` after
// --address=127.0.0.1:0 --log-format=json --log-level=info (later flags
// win; keep the level at info or below: WaitStarted reads the start line).
// Construct it on the test's main thread: the child is killed when the
// thread that forked it exits (PR_SET_PDEATHSIG), so a crashed test leaves
// no server behind. `soft_open_files` > 0 starts it with that soft limit on
// open files (RLIMIT_NOFILE; the hard limit stays).
class ServerProcess {
 public:
  explicit ServerProcess(std::vector<std::string> flags, rlim_t soft_open_files = 0) {
    static std::atomic<int> counter{0};
    log_path_ = std::filesystem::path(::testing::TempDir()) /
                ("ogskel-server-" + std::to_string(::getpid()) + "-" +
                 std::to_string(counter.fetch_add(1)) + ".log");
    std::vector<std::string> args = {OGSKEL_BIN_DIR "/ogskel-server", "--address=127.0.0.1:0",
                                     "--log-format=json", "--log-level=info"};
    args.insert(args.end(), flags.begin(), flags.end());
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int fd = ::open(log_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) return;
    const pid_t parent = ::getpid();
    rlimit files{};
    ::getrlimit(RLIMIT_NOFILE, &files);
    if (soft_open_files > 0) files.rlim_cur = std::min(soft_open_files, files.rlim_max);
    pid_ = ::fork();
    if (pid_ == 0) {
      // Only async-signal-safe calls between fork and exec.
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) ::_exit(127);
      if (soft_open_files > 0) ::setrlimit(RLIMIT_NOFILE, &files);
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    ::close(fd);
  }
  ~ServerProcess() {
    Kill();
    std::error_code ec;
    std::filesystem::remove(log_path_, ec);
  }
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  // WaitStarted waits (bounded: 60 s, the server may run under a sanitizer)
  // for the "start" log line and reads the port from it. False when the
  // process exited first or never logged it.
  bool WaitStarted() {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (pid_ > 0 && std::chrono::steady_clock::now() < deadline) {
      for (const std::string& line : LogLines("start")) {
        port_ = std::atoi(JsonField(line, "port").c_str());
        if (port_ > 0) return true;
      }
      if (!Alive()) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }

  int port() const { return port_; }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  pid_t pid() const { return pid_; }

  // WaitServing polls the health service through `client` (bounded) until it
  // answers SERVING.
  bool WaitServing(Client* client) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < deadline) {
      CallOptions call;
      call.timeout = std::chrono::milliseconds(500);
      auto h = client->CheckHealth("", call);
      if (h.ok() && *h == HealthStatus::kServing) return true;
      if (!Alive()) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }

  // Alive reaps the process if it has exited; false then.
  bool Alive() {
    if (pid_ <= 0) return false;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      exit_status_ = status;
      return false;
    }
    return true;
  }

  // Terminate sends SIGTERM and returns the exit code (-1: killed by a signal).
  int Terminate() {
    if (pid_ <= 0) return -1;
    ::kill(pid_, SIGTERM);
    Reap();
    return WIFEXITED(exit_status_) ? WEXITSTATUS(exit_status_) : -1;
  }

  // Kill sends SIGKILL (no drain, no goodbye on the sockets) and reaps.
  void Kill() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    Reap();
  }

  // Log is everything the server wrote to stdout and stderr so far.
  std::string Log() const { return Slurp(log_path_); }

  // LogLines returns the complete JSON log lines whose event is `event`.
  std::vector<std::string> LogLines(const std::string& event) const {
    return JsonLogLines(Log(), event);
  }

 private:
  void Reap() {
    int status = 0;
    ::waitpid(pid_, &status, 0);
    exit_status_ = status;
    pid_ = -1;
  }

  std::filesystem::path log_path_;
  pid_t pid_ = -1;
  int port_ = -1;
  int exit_status_ = 0;
};

}  // namespace ogskel::testing_support
