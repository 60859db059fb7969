// ogskel/v1/status_mapping.h: the one place mapping absl::Status to
// grpc::Status and back. The codes are numerically identical (Abseil's codes
// were made to match gRPC's); messages pass through unchanged.
#pragma once

#include <string>

#include "absl/status/status.h"
#include "grpcpp/support/status.h"

namespace ogskel::v1 {

// ToGrpcStatus maps an absl::Status to the grpc::Status with the same code
// and message. Codes gRPC does not know become UNKNOWN.
grpc::Status ToGrpcStatus(const absl::Status& status);

// GrpcCodeName is the canonical name of a gRPC status code, as clients and
// gRPC's own tools print it: "OK", "INVALID_ARGUMENT", ...; "UNKNOWN" for a
// value outside 0 .. 16.
std::string GrpcCodeName(grpc::StatusCode code);

// FromGrpcStatus is the inverse of ToGrpcStatus (the error details are
// dropped).
absl::Status FromGrpcStatus(const grpc::Status& status);

}  // namespace ogskel::v1
