// ogskel health / ogskel server-info: ask a running ogskel service. Built only
// with the service (OGSKEL_WITH_SERVICE).
#include <chrono>
#include <cstdio>
#include <memory>

#include "absl/strings/str_format.h"
#include "commands.h"
#include "common.h"
#include "ogskel/client/client.h"
#include "remote_args.h"

namespace ogskel::cli {
namespace {

// ParseRemote parses --server, --timeout and the TLS/token options and makes
// the client; false with *code set (usage error, or --help shown).
bool ParseRemote(const char* cmd, const std::vector<std::string>& argv, const char* help,
                 std::unique_ptr<Client>* client, CallOptions* call, int* code) {
  Args args;
  std::vector<OptionSpec> specs = {{"server", 0, true}, {"timeout", 0, true}};
  for (OptionSpec& spec : SecuritySpecs()) specs.push_back(std::move(spec));
  if (!ParseCommandLine(cmd, specs, argv, &args, code)) return false;
  if (args.Has("help")) {
    std::fputs(help, stdout);
    *code = kExitOk;
    return false;
  }
  if (!args.positionals().empty()) {
    *code = UsageError(cmd, "unexpected argument '" + args.positionals()[0] + "'");
    return false;
  }
  const auto server = args.Value("server");
  if (!server) {
    *code = UsageError(cmd, "missing --server ADDR");
    return false;
  }
  auto timeout = args.GetDouble("timeout", 10, 0.001, 1e7);
  if (!timeout.ok()) {
    *code = UsageError(cmd, timeout.status());
    return false;
  }
  call->timeout = std::chrono::milliseconds(static_cast<long long>(*timeout * 1000));
  ClientOptions options;
  ApplySecurityOptions(args, &options);
  auto c = Client::Create(*server, options);
  if (!c.ok()) {
    *code = UsageError(cmd, c.status());
    return false;
  }
  *client = std::move(*c);
  return true;
}

}  // namespace

int RunHealth(const std::vector<std::string>& argv) {
  std::unique_ptr<Client> client;
  CallOptions call;
  int code = 0;
  if (!ParseRemote("health", argv, kHealthHelp, &client, &call, &code)) return code;
  absl::StatusOr<HealthStatus> health = client->CheckHealth("", call);
  if (!health.ok()) {
    return Failure(absl::StrFormat("%s: not reachable: %s", client->target(),
                                   health.status().ToString()));
  }
  std::printf("%s: %s\n", client->target().c_str(), HealthStatusName(*health));
  return *health == HealthStatus::kServing ? kExitOk : kExitFailure;
}

int RunServerInfo(const std::vector<std::string>& argv) {
  std::unique_ptr<Client> client;
  CallOptions call;
  int code = 0;
  if (!ParseRemote("server-info", argv, kServerInfoHelp, &client, &call, &code)) return code;
  absl::StatusOr<ServerInfo> info = client->GetServerInfo(call);
  if (!info.ok()) {
    return Failure(absl::StrFormat("%s: %s", client->target(),
                                   ExplainRemoteError(info.status()).ToString()));
  }
  std::printf(
      "server:              %s\n"
      "version:             %s\n"
      "workers:             %u\n"
      "queue depth:         %u\n"
      "queued:              %u\n"
      "running:             %u\n"
      "max points:          %llu\n"
      "max message bytes:   %llu\n"
      "memory budget bytes: %llu\n"
      "memory used bytes:   %llu\n",
      client->target().c_str(), info->version.c_str(), info->workers, info->queue_depth,
      info->queued, info->running, static_cast<unsigned long long>(info->max_points),
      static_cast<unsigned long long>(info->max_message_bytes),
      static_cast<unsigned long long>(info->memory_budget_bytes),
      static_cast<unsigned long long>(info->memory_used_bytes));
  return kExitOk;
}

}  // namespace ogskel::cli
