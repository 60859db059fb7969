// remote_args.h: the connection-security options shared by the commands that
// talk to an ogskel service (skeletonize --server, health, server-info):
// TLS, mutual TLS and the bearer token.
#pragma once

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "args.h"
#ifdef OGSKEL_WITH_SERVICE
#include "ogskel/client/client.h"
#endif

// The --help lines of those options, for the commands' help texts.
#define OGSKEL_CLI_SECURITY_HELP                                                               \
  "  --tls                    connect with TLS (implied by the --tls-* options); the\n"       \
  "                           server's certificate is checked against the system's roots\n"   \
  "  --tls-ca FILE            PEM CA certificate(s) to trust instead of the system's\n"       \
  "  --tls-cert FILE          PEM client certificate, for a server requiring mutual TLS\n"    \
  "  --tls-key FILE           PEM private key of --tls-cert\n"                                \
  "  --tls-server-name NAME   host name the server's certificate must carry (default:\n"     \
  "                           the host in ADDR)\n"                                            \
  "  --auth-token-file FILE   send the bearer token in FILE (authorization: Bearer ...)\n"   \
  "                           with every call, for a server run with --auth-token-file\n"

namespace ogskel::cli {

// SecuritySpecs are the option specs of the options above.
std::vector<OptionSpec> SecuritySpecs();

// HasSecurityOption: whether any of them was given.
bool HasSecurityOption(const Args& args);

#ifdef OGSKEL_WITH_SERVICE
// ApplySecurityOptions copies them into `options` (the files are read by
// Client::Create).
void ApplySecurityOptions(const Args& args, ClientOptions* options);
#endif

// ExplainRemoteError adds what to do to an UNAUTHENTICATED status ("missing
// bearer token" -> pass --auth-token-file; "invalid bearer token" -> check
// it); other statuses are returned unchanged.
absl::Status ExplainRemoteError(const absl::Status& status);

}  // namespace ogskel::cli
