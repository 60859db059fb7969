// The ogskel client: one channel, calls on gRPC's callback API
// (ClientBidiReactor over SkeletonizeStream), retries scheduled on one timer
// thread per client. Proto <-> core and status conversion: ogskel/v1 only.
#include "ogskel/client/client.h"

#include <algorithm>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <map>
#include <random>
#include <thread>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "grpcpp/grpcpp.h"
#include "ogskel/v1/convert.h"
#include "ogskel/v1/skeletonizer.grpc.pb.h"
#include "ogskel/v1/status_mapping.h"

namespace ogskel {

// ---- CancelToken ----------------------------------------------------------

void CancelToken::Cancel() {
  std::vector<std::function<void()>> run;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (cancelled_.exchange(true, std::memory_order_acq_rel)) return;
    for (Entry& e : callbacks_) run.push_back(e.fn);
  }
  // Outside the lock: a callback may finish its call, which unregisters.
  for (auto& fn : run) fn();
}

std::uint64_t CancelToken::Register(std::function<void()> on_cancel) {
  std::uint64_t id;
  {
    std::lock_guard<std::mutex> lock(mu_);
    id = next_id_++;
    if (!cancelled()) {
      callbacks_.push_back({id, std::move(on_cancel)});
      return id;
    }
  }
  on_cancel();
  return id;
}

void CancelToken::Unregister(std::uint64_t id) {
  std::lock_guard<std::mutex> lock(mu_);
  callbacks_.erase(std::remove_if(callbacks_.begin(), callbacks_.end(),
                                  [id](const Entry& e) { return e.id == id; }),
                   callbacks_.end());
}

const char* HealthStatusName(HealthStatus status) {
  switch (status) {
    case HealthStatus::kServing: return "SERVING";
    case HealthStatus::kNotServing: return "NOT_SERVING";
    case HealthStatus::kServiceUnknown: return "SERVICE_UNKNOWN";
    default: return "UNKNOWN";
  }
}

namespace {

using Clock = std::chrono::system_clock;

Clock::time_point DeadlineOf(const CallOptions& call) {
  if (call.deadline != Clock::time_point::max()) return call.deadline;
  return Clock::now() + call.timeout;
}

// Retryable: only a busy or unreachable server is worth another attempt;
// UNAUTHENTICATED in particular is not (the same token would be sent again).
bool Retryable(absl::StatusCode code) {
  return code == absl::StatusCode::kUnavailable || code == absl::StatusCode::kResourceExhausted;
}

// Scheduler runs functions at given times on one thread (the client's retry
// backoffs); RunNow moves a pending one to the front (cancellation).
class Scheduler {
 public:
  Scheduler() : thread_([this] { Loop(); }) {}
  ~Scheduler() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
    }
    cv_.notify_all();
    // A client destroyed from a callback run by this thread cannot join it.
    if (thread_.get_id() == std::this_thread::get_id()) {
      thread_.detach();
    } else {
      thread_.join();
    }
  }

  std::uint64_t At(Clock::time_point when, std::function<void()> fn) {
    std::lock_guard<std::mutex> lock(mu_);
    const std::uint64_t id = next_id_++;
    tasks_.emplace(std::make_pair(when, id), std::move(fn));
    cv_.notify_all();
    return id;
  }

  void RunNow(std::uint64_t id) {
    std::lock_guard<std::mutex> lock(mu_);
    for (auto it = tasks_.begin(); it != tasks_.end(); ++it) {
      if (it->first.second != id) continue;
      auto fn = std::move(it->second);
      tasks_.erase(it);
      tasks_.emplace(std::make_pair(Clock::time_point::min(), id), std::move(fn));
      cv_.notify_all();
      return;
    }
  }

 private:
  void Loop() {
    std::unique_lock<std::mutex> lock(mu_);
    while (true) {
      if (tasks_.empty()) {
        if (stop_) return;
        cv_.wait(lock);
        continue;
      }
      auto it = tasks_.begin();
      if (it->first.first > Clock::now()) {
        cv_.wait_until(lock, it->first.first);
        continue;
      }
      auto fn = std::move(it->second);
      tasks_.erase(it);
      lock.unlock();
      fn();
      lock.lock();
    }
  }

  std::mutex mu_;
  std::condition_variable cv_;
  std::map<std::pair<Clock::time_point, std::uint64_t>, std::function<void()>> tasks_;
  std::uint64_t next_id_ = 1;
  bool stop_ = false;
  std::thread thread_;  // last: started after the fields above exist
};

}  // namespace

// ---- Client::Impl -----------------------------------------------------------

class Client::Impl {
 public:
  Impl(std::string target, ClientOptions options, std::shared_ptr<grpc::Channel> channel,
       std::string authorization)
      : target_(std::move(target)),
        options_(std::move(options)),
        authorization_(std::move(authorization)),
        channel_(std::move(channel)),
        stub_(v1::Skeletonizer::NewStub(channel_)),
        health_(grpc::health::v1::Health::NewStub(channel_)),
        rng_(std::random_device{}()) {}

  ~Impl() {
    // Calls reference the stub and the scheduler, attempts hold channel
    // references (in their ClientContext): wait for both, so that the
    // channel's last reference goes here, never on a gRPC thread.
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [this] { return active_ == 0; });
  }

  // CallStarted / CallEnded bracket each call and each attempt.
  void CallStarted() {
    std::lock_guard<std::mutex> lock(mu_);
    ++active_;
  }
  void CallEnded() {
    std::lock_guard<std::mutex> lock(mu_);
    if (--active_ == 0) cv_.notify_all();
  }

  // Backoff is the delay before retry `attempt` + 1 after attempt `attempt`
  // failed; `pushback` (>= 0) is the server's hint.
  std::chrono::milliseconds Backoff(int attempt, long long pushback) {
    if (pushback >= 0) {
      return std::min(std::chrono::milliseconds(pushback), options_.max_pushback);
    }
    double ms = static_cast<double>(options_.initial_backoff.count()) *
                std::pow(options_.backoff_multiplier, attempt - 1);
    ms = std::min(ms, static_cast<double>(options_.max_backoff.count()));
    double factor;
    {
      std::lock_guard<std::mutex> lock(rng_mu_);
      std::uniform_real_distribution<double> jitter(1 - options_.jitter, 1 + options_.jitter);
      factor = jitter(rng_);
    }
    return std::chrono::milliseconds(static_cast<long long>(std::max(0.0, ms * factor)));
  }

  // Prepare sets what every attempt's context carries: the deadline and the
  // token.
  void Prepare(Clock::time_point deadline, grpc::ClientContext* ctx) const {
    ctx->set_deadline(deadline);
    if (!authorization_.empty()) ctx->AddMetadata("authorization", authorization_);
  }

  const std::string target_;
  const ClientOptions options_;
  const std::string authorization_;  // "Bearer <token>", or empty
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::Skeletonizer::Stub> stub_;
  std::unique_ptr<grpc::health::v1::Health::Stub> health_;
  Scheduler scheduler_;

 private:
  std::mutex mu_;  // guards active_
  std::condition_variable cv_;
  int active_ = 0;
  std::mutex rng_mu_;
  std::mt19937_64 rng_;
};

namespace {

class Attempt;

// Call is one Skeletonize call across its attempts. Shared by the current
// attempt, a pending backoff and (weakly) the cancel token.
class Call : public std::enable_shared_from_this<Call> {
 public:
  Call(Client::Impl* impl, PointCloudView cloud, v1::JobOptions options, CallOptions call,
       SkeletonCallback done)
      : impl_(impl),
        cloud_(cloud),
        options_(std::move(options)),
        call_(std::move(call)),
        done_(std::move(done)),
        deadline_(DeadlineOf(call_)),
        max_attempts_(call_.max_attempts > 0 ? call_.max_attempts : impl->options_.max_attempts) {
    if (call_.chunk_points == 0) call_.chunk_points = 1;
    options_.set_expected_points(cloud.size);
    options_.set_client_job_id(call_.client_job_id);
    v1::SetOrigin(call_.origin, &options_);
  }

  void Start();
  void Cancel();
  // DropAttempt releases the call's reference to the attempt that ended.
  void DropAttempt();
  // AttemptDone is called by an attempt's OnDone.
  void AttemptDone(const grpc::Status& status, long long pushback,
                   absl::StatusOr<Skeleton> result);

  Client::Impl* impl() const { return impl_; }
  PointCloudView cloud() const { return cloud_; }
  const v1::JobOptions& options() const { return options_; }
  const CallOptions& call() const { return call_; }
  Clock::time_point deadline() const { return deadline_; }

 private:
  void StartAttempt();
  void Finish(absl::StatusOr<Skeleton> result);

  Client::Impl* const impl_;
  const PointCloudView cloud_;
  v1::JobOptions options_;
  CallOptions call_;
  SkeletonCallback done_;
  const Clock::time_point deadline_;
  const int max_attempts_;
  std::uint64_t cancel_id_ = 0;

  std::mutex mu_;  // guards the fields below
  int attempts_ = 0;
  bool cancelled_ = false;
  std::shared_ptr<Attempt> current_;
  std::uint64_t backoff_task_ = 0;  // pending scheduler task, 0 = none
};

// Attempt is one SkeletonizeStream RPC: writes the options and the chunks
// one at a time (encoding each just before it is sent), reads events until
// the stream ends. Keeps itself alive until OnDone.
class Attempt : public grpc::ClientBidiReactor<v1::SkeletonizeRequest, v1::SkeletonizeEvent> {
 public:
  explicit Attempt(std::shared_ptr<Call> call) : active_(call->impl()), call_(std::move(call)) {}

  void Start(std::shared_ptr<Attempt> self) {
    self_ = std::move(self);
    call_->impl()->Prepare(call_->deadline(), &ctx_);
    call_->impl()->stub_->async()->SkeletonizeStream(&ctx_, this);
    *request_.mutable_options() = call_->options();
    StartWrite(&request_);
    StartRead(&event_);
    StartCall();
  }

  void TryCancel() { ctx_.TryCancel(); }

  void OnWriteDone(bool ok) override {
    if (!ok) return;  // the stream is broken; OnDone follows
    const PointCloudView cloud = call_->cloud();
    if (next_ < cloud.size) {
      const std::size_t n = std::min(call_->call().chunk_points, cloud.size - next_);
      request_.Clear();
      v1::EncodePoints(cloud.point(next_), n, request_.mutable_points());
      next_ += n;
      StartWrite(&request_);
    } else {
      StartWritesDone();
    }
  }

  void OnReadDone(bool ok) override {
    if (!ok) return;
    const CallOptions& call = call_->call();
    switch (event_.event_case()) {
      case v1::SkeletonizeEvent::kAccepted:
        if (call.on_accepted)
          call.on_accepted(event_.accepted().queue_position(), event_.accepted().job_id());
        break;
      case v1::SkeletonizeEvent::kProgress:
        if (call.on_progress)
          call.on_progress(v1::FromProto(event_.progress().phase()), event_.progress().fraction());
        break;
      case v1::SkeletonizeEvent::kResult:
        result_ = v1::FromProto(event_.result());
        has_result_ = true;
        break;
      default:
        break;
    }
    StartRead(&event_);
  }

  void OnDone(const grpc::Status& status) override {
    long long pushback = -1;
    const auto& trailers = ctx_.GetServerTrailingMetadata();
    if (auto it = trailers.find("grpc-retry-pushback-ms"); it != trailers.end()) {
      long long v = -1;
      const char* begin = it->second.data();
      const char* end = begin + it->second.size();
      if (auto [p, ec] = std::from_chars(begin, end, v); ec == std::errc() && p == end && v >= 0)
        pushback = v;
    }
    absl::StatusOr<Skeleton> result = absl::InternalError("the server sent no result");
    if (has_result_) result = std::move(result_);
    const grpc::Status final_status = status;
    std::shared_ptr<Call> call = std::move(call_);
    // Destroy this attempt (its ClientContext and channel reference) before
    // the call can finish: once it has, the client may be destroyed, and the
    // channel's last reference dropped on this gRPC thread would tear down
    // gRPC's callback threads from one of them (gRPC 1.51 then frees its
    // completion queue twice).
    call->DropAttempt();
    self_.reset();  // the last reference: `this` is gone from here on
    call->AttemptDone(final_status, pushback, std::move(result));
  }

 private:
  // ActiveRef counts the attempt as active in the client until it is
  // destroyed; first member, so it is released after ctx_.
  struct ActiveRef {
    explicit ActiveRef(Client::Impl* client) : impl(client) { impl->CallStarted(); }
    ~ActiveRef() { impl->CallEnded(); }
    ActiveRef(const ActiveRef&) = delete;
    ActiveRef& operator=(const ActiveRef&) = delete;
    Client::Impl* const impl;
  };

  ActiveRef active_;
  std::shared_ptr<Call> call_;
  std::shared_ptr<Attempt> self_;
  grpc::ClientContext ctx_;
  v1::SkeletonizeRequest request_;
  v1::SkeletonizeEvent event_;
  std::size_t next_ = 0;  // next point to send
  bool has_result_ = false;
  absl::StatusOr<Skeleton> result_;
};

void Call::Start() {
  impl_->CallStarted();
  if (call_.cancel != nullptr) {
    std::weak_ptr<Call> weak = weak_from_this();
    cancel_id_ = call_.cancel->Register([weak] {
      if (auto self = weak.lock()) self->Cancel();
    });
  }
  StartAttempt();
}

void Call::StartAttempt() {
  std::shared_ptr<Attempt> attempt;
  {
    std::lock_guard<std::mutex> lock(mu_);
    backoff_task_ = 0;
    if (cancelled_) {
      // Fall through to Finish below.
    } else {
      ++attempts_;
      attempt = std::make_shared<Attempt>(shared_from_this());
      current_ = attempt;
    }
  }
  if (!attempt) {
    Finish(absl::CancelledError("the call was cancelled"));
    return;
  }
  attempt->Start(attempt);
}

void Call::Cancel() {
  std::shared_ptr<Attempt> attempt;
  std::uint64_t task = 0;
  {
    std::lock_guard<std::mutex> lock(mu_);
    cancelled_ = true;
    attempt = current_;
    task = backoff_task_;
  }
  // Outside the lock: either may finish the call on this thread.
  if (attempt) attempt->TryCancel();
  if (task != 0) impl_->scheduler_.RunNow(task);
}

void Call::DropAttempt() {
  std::shared_ptr<Attempt> attempt;
  {
    std::lock_guard<std::mutex> lock(mu_);
    attempt = std::move(current_);
  }
  // Outside the lock: this may destroy the attempt.
}

void Call::AttemptDone(const grpc::Status& status, long long pushback,
                       absl::StatusOr<Skeleton> result) {
  absl::Status error = v1::FromGrpcStatus(status);
  if (status.ok() && !result.ok()) error = result.status();
  int attempts;
  bool cancelled;
  {
    std::lock_guard<std::mutex> lock(mu_);
    attempts = attempts_;
    cancelled = cancelled_;
  }
  if (error.ok()) {
    Finish(std::move(result));
    return;
  }
  if (cancelled && error.code() != absl::StatusCode::kDeadlineExceeded) {
    Finish(absl::CancelledError("the call was cancelled"));
    return;
  }
  if (!Retryable(error.code()) || attempts >= max_attempts_) {
    Finish(error);
    return;
  }
  const std::chrono::milliseconds delay = impl_->Backoff(attempts, pushback);
  const Clock::time_point when = Clock::now() + delay;
  if (when >= deadline_) {
    Finish(error);  // no time left for another attempt: the last error says most
    return;
  }
  if (call_.on_retry) call_.on_retry(error, attempts, delay);
  std::shared_ptr<Call> self = shared_from_this();
  std::lock_guard<std::mutex> lock(mu_);
  if (cancelled_) {
    // Cancelled after the check above: start (and at once finish) now.
    backoff_task_ = impl_->scheduler_.At(Clock::time_point::min(), [self] { self->StartAttempt(); });
  } else {
    backoff_task_ = impl_->scheduler_.At(when, [self] { self->StartAttempt(); });
  }
}

void Call::Finish(absl::StatusOr<Skeleton> result) {
  if (call_.cancel != nullptr) call_.cancel->Unregister(cancel_id_);
  SkeletonCallback done = std::move(done_);
  Client::Impl* impl = impl_;
  done(std::move(result));
  impl->CallEnded();  // last: the client may be destroyed from here on
}

// ReadSmallFile reads a PEM or token file for Create; errors name `what` and
// the path, never the content. The size cap stops a wrong path such as
// /dev/zero from being read forever.
absl::StatusOr<std::string> ReadSmallFile(const char* what, const std::string& path) {
  constexpr std::size_t kMaxBytes = 1u << 20;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) {
    return absl::InvalidArgumentError(
        absl::StrCat(what, " ", path, ": cannot open: ", std::strerror(errno)));
  }
  std::string data(kMaxBytes + 1, '\0');
  data.resize(std::fread(data.data(), 1, data.size(), f.get()));
  if (std::ferror(f.get()))
    return absl::InvalidArgumentError(absl::StrCat(what, " ", path, ": cannot read"));
  if (data.size() > kMaxBytes)
    return absl::InvalidArgumentError(absl::StrCat(what, " ", path, ": larger than 1 MiB"));
  if (data.empty()) return absl::InvalidArgumentError(absl::StrCat(what, " ", path, ": empty file"));
  return data;
}

// ReadPem reads a PEM file and checks that it holds a block whose label ends
// in `label` ("CERTIFICATE", "PRIVATE KEY"). Only a first check: gRPC parses
// the files when it connects and fails the call with UNAVAILABLE if they
// are broken in another way.
absl::StatusOr<std::string> ReadPem(const char* what, const std::string& path,
                                    const char* label) {
  absl::StatusOr<std::string> pem = ReadSmallFile(what, path);
  if (!pem.ok()) return pem;
  if (!absl::StrContains(*pem, "-----BEGIN ") ||
      !absl::StrContains(*pem, absl::StrCat(label, "-----"))) {
    return absl::InvalidArgumentError(
        absl::StrCat(what, " ", path, ": no PEM ", absl::AsciiStrToLower(label), " in it"));
  }
  return pem;
}

// ChannelCredentials builds the channel's credentials from the TLS options
// (plaintext when TLS is off).
absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> ChannelCredentials(
    const ClientOptions& o) {
  const bool tls = o.tls || !o.tls_ca_file.empty() || !o.tls_cert_file.empty() ||
                   !o.tls_key_file.empty() || !o.tls_server_name.empty();
  if (!tls) return grpc::InsecureChannelCredentials();
  if (o.tls_cert_file.empty() != o.tls_key_file.empty()) {
    return absl::InvalidArgumentError(
        "the TLS client certificate and key files must be given together");
  }
  grpc::SslCredentialsOptions ssl;
  if (!o.tls_ca_file.empty()) {
    absl::StatusOr<std::string> ca = ReadPem("TLS CA file", o.tls_ca_file, "CERTIFICATE");
    if (!ca.ok()) return ca.status();
    ssl.pem_root_certs = std::move(*ca);
  }
  if (!o.tls_cert_file.empty()) {
    absl::StatusOr<std::string> cert =
        ReadPem("TLS client certificate file", o.tls_cert_file, "CERTIFICATE");
    if (!cert.ok()) return cert.status();
    absl::StatusOr<std::string> key = ReadPem("TLS client key file", o.tls_key_file, "PRIVATE KEY");
    if (!key.ok()) return key.status();
    ssl.pem_cert_chain = std::move(*cert);
    ssl.pem_private_key = std::move(*key);
  }
  return grpc::SslCredentials(ssl);
}

// Authorization returns the header value "Bearer <token>" from the options
// ("" when no token is set).
absl::StatusOr<std::string> Authorization(const ClientOptions& o) {
  if (!o.auth_token.empty() && !o.auth_token_file.empty())
    return absl::InvalidArgumentError("give auth_token or auth_token_file, not both");
  std::string token = o.auth_token;
  std::string source = "the token";
  if (!o.auth_token_file.empty()) {
    absl::StatusOr<std::string> data = ReadSmallFile("token file", o.auth_token_file);
    if (!data.ok()) return data.status();
    token = std::string(absl::StripTrailingAsciiWhitespace(*data));
    source = absl::StrCat("token file ", o.auth_token_file, ": the token");
    if (token.empty()) return absl::InvalidArgumentError(absl::StrCat(source, " is empty"));
  }
  if (token.empty()) return std::string();
  for (char c : token) {
    if (c < 0x20 || c > 0x7e) {
      return absl::InvalidArgumentError(absl::StrCat(
          source, " has a character a header cannot carry (only printable ASCII)"));
    }
  }
  return absl::StrCat("Bearer ", token);
}

}  // namespace

// ---- Client -----------------------------------------------------------------

absl::StatusOr<std::unique_ptr<Client>> Client::Create(std::string target,
                                                       ClientOptions options) {
  if (target.empty()) return absl::InvalidArgumentError("empty server address");
  if (options.max_attempts < 1) return absl::InvalidArgumentError("max_attempts must be >= 1");
  if (!(options.jitter >= 0 && options.jitter <= 1))
    return absl::InvalidArgumentError("jitter must be 0 .. 1");
  if (!(options.backoff_multiplier >= 1))
    return absl::InvalidArgumentError("backoff_multiplier must be >= 1");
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
      ChannelCredentials(options);
  if (!credentials.ok()) return credentials.status();
  if (!options.tls_server_name.empty()) args.SetSslTargetNameOverride(options.tls_server_name);
  absl::StatusOr<std::string> authorization = Authorization(options);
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
  auto c = std::make_shared<Call>(impl_.get(), cloud, v1::ToProtoOptions(options), call,
                                  std::move(done));
  c->Start();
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
  impl_->Prepare(DeadlineOf(call), &ctx);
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
  impl_->Prepare(DeadlineOf(call), &ctx);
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
