// ogskel/v1/status_mapping.h: the one place mapping absl::Status to
// grpc::Status and back. The codes are numerically identical (Abseil's codes
// were made to match gRPC's); messages pass through unchanged.
#pragma once

#include "absl/status/status.h"
#include "grpcpp/support/status.h"

namespace ogskel::v1 {

// ToGrpcStatus maps an absl::Status to the grpc::Status with the same code
// and message. Codes gRPC does not know become UNKNOWN.
grpc::Status ToGrpcStatus(const absl::Status& status);

// FromGrpcStatus is the inverse of ToGrpcStatus (the error details are
// dropped).
absl::Status FromGrpcStatus(const grpc::Status& status);

}  // namespace ogskel::v1
