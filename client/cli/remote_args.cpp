#include "remote_args.h"

#include "absl/strings/str_cat.h"

namespace ogskel::cli {

std::vector<OptionSpec> SecuritySpecs() {
  return {{"tls", 0, false},       {"tls-ca", 0, true},          {"tls-cert", 0, true},
          {"tls-key", 0, true},    {"tls-server-name", 0, true}, {"auth-token-file", 0, true}};
}

bool HasSecurityOption(const Args& args) {
  for (const OptionSpec& spec : SecuritySpecs()) {
    if (args.Has(spec.name)) return true;
  }
  return false;
}

#ifdef OGSKEL_WITH_SERVICE
void ApplySecurityOptions(const Args& args, ClientOptions* options) {
  options->tls = args.Has("tls");
  options->tls_ca_file = args.Value("tls-ca").value_or("");
  options->tls_cert_file = args.Value("tls-cert").value_or("");
  options->tls_key_file = args.Value("tls-key").value_or("");
  options->tls_server_name = args.Value("tls-server-name").value_or("");
  options->auth_token_file = args.Value("auth-token-file").value_or("");
}
#endif

absl::Status ExplainRemoteError(const absl::Status& status) {
  if (status.code() != absl::StatusCode::kUnauthenticated) return status;
  const std::string message(status.message());
  const char* hint = message == "missing bearer token"
                         ? "the server needs a token: pass --auth-token-file FILE"
                         : "the server refused the token: check --auth-token-file";
  return absl::UnauthenticatedError(absl::StrCat(message, " (", hint, ")"));
}

}  // namespace ogskel::cli
