// reflection.h: grpc.reflection.v1alpha.ServerReflection (what grpcurl and
// other tools ask), served by ogskel-server itself rather than by gRPC's
// reflection plugin, so that a server with a token requires it here too.
// Answers from the descriptors linked into the server (protobuf's generated
// pool).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "grpc/reflection/v1alpha/reflection.grpc.pb.h"
#include "grpcpp/grpcpp.h"

namespace ogskel::server {

class ReflectionService final
    : public grpc::reflection::v1alpha::ServerReflection::CallbackService {
 public:
  // Authenticate checks a call (OK when no token is required); see
  // SkeletonizerService::Authenticate.
  using Authenticate =
      std::function<absl::Status(grpc::CallbackServerContext* context, const char* method)>;

  // `services` are the full names list_services answers.
  ReflectionService(std::vector<std::string> services, Authenticate authenticate);

  grpc::ServerBidiReactor<grpc::reflection::v1alpha::ServerReflectionRequest,
                          grpc::reflection::v1alpha::ServerReflectionResponse>*
  ServerReflectionInfo(grpc::CallbackServerContext* context) override;

  // Answer fills `response` for one request; `sent` are the files already
  // sent on this stream (a file and the files it imports go once each).
  void Answer(const grpc::reflection::v1alpha::ServerReflectionRequest& request,
              std::vector<std::string>* sent,
              grpc::reflection::v1alpha::ServerReflectionResponse* response) const;

 private:
  const std::vector<std::string> services_;
  const Authenticate authenticate_;
};

}  // namespace ogskel::server
