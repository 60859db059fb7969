// The ogskel client: Client's own methods. The call and its retries are in
// call.cpp, the channel's credentials in credentials.cpp, the retry timer in
// scheduler.h; proto <-> core and status conversion: ogskel/v1 only.
#include "ogskel/client/client.h"

#include <future>
#include <memory>
#include <utility>

#include "absl/strings/str_cat.h"
#include "call.h"
#include "client_impl.h"
#include "credentials.h"
#include "grpc/grpc.h"
#include "grpcpp/grpcpp.h"
#include "ogskel/v1/convert.h"
#include "ogskel/v1/status_mapping.h"

namespace ogskel {

const char* HealthStatusName(HealthStatus status) {
  switch (status) {
    case HealthStatus::kServing: return "SERVING";
    case HealthStatus::kNotServing: return "NOT_SERVING";
    case HealthStatus::kServiceUnknown: return "SERVICE_UNKNOWN";
    default: return "UNKNOWN";
  }
}

// ---- Client -----------------------------------------------------------------

absl::StatusOr<std::unique_ptr<Client>> Client::Create(std::string target,
                                                       ClientOptions options) {
  if (target.empty()) return absl::InvalidArgumentError("empty server address");
  // gRPC stays initialised from the first Client to the end of the process.
  // Otherwise destroying the last channel runs grpc_shutdown, which joins
  // gRPC's executor threads, and one of them can be waiting in epoll for a
  // timer up to 10 s away (gRPC 1.51): `ogskel skeletonize --server` wrote its
  // results and then took 10 s to exit, in 4 runs of 40 against a local
  // server. A process that ends needs no shutdown of gRPC.
  static const bool grpc_kept = [] {
    grpc_init();
    return true;
  }();
  (void)grpc_kept;
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(options.max_message_bytes);
  args.SetMaxSendMessageSize(options.max_message_bytes);
  if (!options.load_balancing_policy.empty()) {
    args.SetLoadBalancingPolicyName(options.load_balancing_policy);
    args.SetServiceConfigJSON(absl::StrCat(R"({"loadBalancingConfig":[{")",
                                           options.load_balancing_policy, R"(":{}}]})"));
  }
  // The client does its own retries (it holds the cloud); gRPC's would
  // buffer every message of the stream.
  args.SetInt(GRPC_ARG_ENABLE_RETRIES, 0);
  absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> credentials =
      client_internal::ChannelCredentials(options);
  if (!credentials.ok()) return credentials.status();
  if (!options.tls_server_name.empty()) args.SetSslTargetNameOverride(options.tls_server_name);
  absl::StatusOr<std::string> authorization = client_internal::Authorization(options);
  if (!authorization.ok()) return authorization.status();
  auto channel = grpc::CreateCustomChannel(target, *credentials, args);
  if (!channel) return absl::InvalidArgumentError(absl::StrCat("bad server address '", target, "'"));
  return std::unique_ptr<Client>(new Client(std::make_unique<Impl>(
      std::move(target), std::move(options), std::move(channel), std::move(*authorization))));
}

Client::Client(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Client::~Client() = default;

const std::string& Client::target() const { return impl_->target_; }

void Client::SkeletonizeAsync(PointCloudView cloud, const SkeletonizeOptions& options,
                              const CallOptions& call, SkeletonCallback done) {
  if (absl::Status s = ValidateOptions(options); !s.ok()) {
    done(s);
    return;
  }
  if (absl::Status s = ValidateRetryPolicy(call.retry); !s.ok()) {
    done(s);
    return;
  }
  client_internal::StartSkeletonizeCall(impl_.get(), cloud, v1::ToProtoOptions(options), call,
                                        std::move(done));
}

std::future<absl::StatusOr<Skeleton>> Client::SkeletonizeAsync(PointCloudView cloud,
                                                               const SkeletonizeOptions& options,
                                                               const CallOptions& call) {
  auto promise = std::make_shared<std::promise<absl::StatusOr<Skeleton>>>();
  std::future<absl::StatusOr<Skeleton>> future = promise->get_future();
  SkeletonizeAsync(cloud, options, call,
                   [promise](absl::StatusOr<Skeleton> r) { promise->set_value(std::move(r)); });
  return future;
}

absl::StatusOr<Skeleton> Client::Skeletonize(PointCloudView cloud,
                                             const SkeletonizeOptions& options,
                                             const CallOptions& call) {
  return SkeletonizeAsync(cloud, options, call).get();
}

absl::StatusOr<ServerInfo> Client::GetServerInfo(const CallOptions& call) {
  grpc::ClientContext ctx;
  impl_->Prepare(client_internal::DeadlineOf(call), &ctx);
  v1::ServerInfo info;
  const grpc::Status status = impl_->stub_->GetServerInfo(&ctx, v1::GetServerInfoRequest(), &info);
  if (!status.ok()) return v1::FromGrpcStatus(status);
  ServerInfo out;
  out.version = info.version();
  out.max_points = info.limits().max_points();
  out.max_message_bytes = info.limits().max_message_bytes();
  out.memory_budget_bytes = info.limits().memory_budget_bytes();
  out.workers = info.workers();
  out.queue_depth = info.queue_depth();
  out.queued = info.queued();
  out.running = info.running();
  out.memory_used_bytes = info.memory_used_bytes();
  return out;
}

absl::StatusOr<HealthStatus> Client::CheckHealth(const std::string& service,
                                                 const CallOptions& call) {
  grpc::ClientContext ctx;
  impl_->Prepare(client_internal::DeadlineOf(call), &ctx);
  grpc::health::v1::HealthCheckRequest request;
  request.set_service(service);
  grpc::health::v1::HealthCheckResponse response;
  const grpc::Status status = impl_->health_->Check(&ctx, request, &response);
  if (status.error_code() == grpc::StatusCode::NOT_FOUND) return HealthStatus::kServiceUnknown;
  if (!status.ok()) return v1::FromGrpcStatus(status);
  switch (response.status()) {
    case grpc::health::v1::HealthCheckResponse::SERVING: return HealthStatus::kServing;
    case grpc::health::v1::HealthCheckResponse::NOT_SERVING: return HealthStatus::kNotServing;
    case grpc::health::v1::HealthCheckResponse::SERVICE_UNKNOWN:
      return HealthStatus::kServiceUnknown;
    default: return HealthStatus::kUnknown;
  }
}

}  // namespace ogskel
