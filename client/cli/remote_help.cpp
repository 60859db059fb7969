// The help texts of `ogskel health` and `ogskel server-info`: in a file of
// their own, because `ogskel` shows them without the gRPC client linked in
// (remote_exec.h).
#include "commands.h"
#include "remote_args.h"

namespace ogskel::cli {

// The options both commands take (ParseRemote in cmd_remote.cpp).
#define OGSKEL_CLI_REMOTE_OPTIONS_HELP                                         \
  "Options:\n"                                                                 \
  "  --server ADDR            host:port, dns:///name:port or ipv4:a:p,b:p\n"   \
  "  --timeout S              seconds to wait for the answer (default 10)\n"   \
  OGSKEL_CLI_SECURITY_HELP                                                     \
  "  -h, --help               show this help\n"

const char kHealthHelp[] =
    "Usage: ogskel health --server ADDR [--timeout S] [TLS options]\n"
    "\n"
    "Asks the service at ADDR for its health (grpc.health.v1). Prints the status;\n"
    "exit code 0 when it is SERVING, 1 otherwise (not serving, unreachable). Health\n"
    "needs no token; a TLS server needs --tls or --tls-ca (and, with mutual TLS,\n"
    "--tls-cert and --tls-key).\n"
    "\n"
    OGSKEL_CLI_REMOTE_OPTIONS_HELP;

const char kServerInfoHelp[] =
    "Usage: ogskel server-info --server ADDR [--timeout S] [TLS and token options]\n"
    "\n"
    "Prints the version, limits, workers and current queue of the service at ADDR.\n"
    "\n"
    OGSKEL_CLI_REMOTE_OPTIONS_HELP;

#undef OGSKEL_CLI_REMOTE_OPTIONS_HELP

}  // namespace ogskel::cli
