// call.h: one Skeletonize call of a Client across its attempts: each attempt
// is a SkeletonizeStream RPC on gRPC's callback API (ClientBidiReactor) that
// streams the cloud chunk by chunk; a failed attempt is retried after a
// backoff (the client's Scheduler) while the status, the attempt count and
// the deadline allow.
#pragma once

#include "ogskel/client/client.h"
#include "ogskel/v1/skeletonizer.pb.h"

namespace ogskel::client_internal {

// StartSkeletonizeCall starts the call and returns; `done` gets the result,
// once. `cloud`'s storage and call.cancel must stay valid until then.
void StartSkeletonizeCall(Client::Impl* impl, PointCloudView cloud, v1::JobOptions options,
                          CallOptions call, SkeletonCallback done);

}  // namespace ogskel::client_internal
