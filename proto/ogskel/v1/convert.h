// ogskel/v1/convert.h: conversion between the ogskel.v1 protobuf messages and
// the core's types. The only code that sees both; the server and the client
// both use it, so the wire format is defined here and in skeletonizer.proto
// alone. No gRPC here (see status_mapping.h for status codes).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "ogskel/core/run_control.h"
#include "ogskel/core/skeleton.h"
#include "ogskel/core/skeletonize.h"
#include "ogskel/v1/skeletonizer.pb.h"

namespace ogskel::v1 {

// kBytesPerPoint: a point on the wire is three little-endian float32.
inline constexpr std::size_t kBytesPerPoint = 12;

// ToCoreOptions maps JobOptions to the core's options, field by field as
// ogskel/options/option_table.h names them (by protobuf reflection: a field
// that is set overrides the core's default), and validates them the one way
// (options::ValidateNamed): InvalidArgument naming the field as
// "JobOptions.<field>". The origin is checked too (finite), see OriginOf.
absl::StatusOr<SkeletonizeOptions> ToCoreOptions(const JobOptions& options);

// ToProtoOptions is the inverse of ToCoreOptions: it sets the fields whose
// value differs from the core's default (unset = default on the server too);
// the client job id, expected point count and origin are left empty.
JobOptions ToProtoOptions(const SkeletonizeOptions& options);

// The origin of a job's points (JobOptions.origin; (0, 0, 0) when unset) and
// its inverse. InvalidArgument for a non-finite coordinate.
absl::StatusOr<std::array<double, 3>> OriginOf(const JobOptions& options);
void SetOrigin(const std::array<double, 3>& origin, JobOptions* options);

// EncodePoints appends `count` points (interleaved x, y, z) to `out` in the
// wire format of SkeletonizeRequest.points.
void EncodePoints(const float* xyz, std::size_t count, std::string* out);

// DecodePoints appends the points of one wire chunk to `xyz`. InvalidArgument
// when the length is not a multiple of 12 bytes, or for a NaN/Inf coordinate,
// naming the point's index in the whole cloud (`first_index` is the index of
// the chunk's first point) and its axis. On error `xyz` is left unchanged.
absl::Status DecodePoints(std::string_view bytes, std::uint64_t first_index,
                          std::vector<float>* xyz);

// ToProto writes `skeleton` into `response` (replacing its nodes, edges,
// labels and stats; job_id is untouched), with `origin` added to every node
// position (the skeleton of points relative to it). Labels are written only
// when the skeleton has them.
void ToProto(const Skeleton& skeleton, SkeletonizeResponse* response);
void ToProto(const Skeleton& skeleton, const std::array<double, 3>& origin,
             SkeletonizeResponse* response);
void ToProto(const ogskel::SkeletonStats& stats, v1::SkeletonStats* out);

// FromProto reads a response back into a Skeleton. InvalidArgument when the
// arrays are inconsistent (positions not 3 per node, weights or radii not one
// per node, an odd number of edge indices, an edge index out of range or an
// edge not a < b, a label neither a node index nor 0xFFFFFFFF).
absl::StatusOr<Skeleton> FromProto(const SkeletonizeResponse& response);
ogskel::SkeletonStats FromProto(const v1::SkeletonStats& stats);

// ToProto / FromProto map the core's phases to the wire enum and back
// (PHASE_UNSPECIFIED and unknown values map to Phase::kValidate).
v1::Phase ToProto(ogskel::Phase phase);
ogskel::Phase FromProto(v1::Phase phase);

}  // namespace ogskel::v1
