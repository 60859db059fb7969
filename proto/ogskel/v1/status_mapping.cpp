#include "ogskel/v1/status_mapping.h"

#include <string>

namespace ogskel::v1 {

grpc::Status ToGrpcStatus(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  const int code = static_cast<int>(status.code());
  // grpc::StatusCode covers 0 .. 16, the same values as absl::StatusCode.
  const auto grpc_code = (code >= 0 && code <= grpc::StatusCode::UNAUTHENTICATED)
                             ? static_cast<grpc::StatusCode>(code)
                             : grpc::StatusCode::UNKNOWN;
  return grpc::Status(grpc_code, std::string(status.message()));
}

std::string GrpcCodeName(grpc::StatusCode code) {
  const int c = static_cast<int>(code);
  if (c < 0 || c > grpc::StatusCode::UNAUTHENTICATED) return "UNKNOWN";
  // Abseil's names are gRPC's canonical ones, for the same numeric codes.
  return absl::StatusCodeToString(static_cast<absl::StatusCode>(c));
}

absl::Status FromGrpcStatus(const grpc::Status& status) {
  if (status.ok()) return absl::OkStatus();
  const int code = static_cast<int>(status.error_code());
  const auto absl_code = (code >= 0 && code <= static_cast<int>(absl::StatusCode::kUnauthenticated))
                             ? static_cast<absl::StatusCode>(code)
                             : absl::StatusCode::kUnknown;
  return absl::Status(absl_code, status.error_message());
}

}  // namespace ogskel::v1
