// credentials.h: what a Client's security options become: the channel's
// credentials (plaintext, TLS, mutual TLS) and the bearer token's header. The
// files are read here, once, by Client::Create; errors name the file, never
// its content.
#pragma once

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "grpcpp/security/credentials.h"
#include "ogskel/client/options.h"

namespace ogskel::client_internal {

// ChannelCredentials builds the channel's credentials from the TLS options
// (plaintext when TLS is off). InvalidArgument naming a file that cannot be
// read or holds no PEM certificate / key.
absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> ChannelCredentials(
    const ClientOptions& options);

// Authorization returns the header value "Bearer <token>" from the options
// ("" when no token is set). InvalidArgument for both a token and a token
// file, an unreadable or empty file, or a token a header cannot carry.
absl::StatusOr<std::string> Authorization(const ClientOptions& options);

}  // namespace ogskel::client_internal
