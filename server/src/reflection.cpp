#include "reflection.h"

#include <algorithm>
#include <deque>
#include <utility>

#include "google/protobuf/descriptor.h"
#include "google/protobuf/descriptor.pb.h"
#include "grpc/health/v1/health.pb.h"
#include "ogskel/v1/skeletonizer.pb.h"
#include "ogskel/v1/status_mapping.h"

namespace ogskel::server {
namespace {

namespace r = grpc::reflection::v1alpha;
namespace pb = google::protobuf;

void NotFound(const std::string& what, r::ServerReflectionResponse* response) {
  response->mutable_error_response()->set_error_code(grpc::StatusCode::NOT_FOUND);
  response->mutable_error_response()->set_error_message(what + " not found");
}

// AddFile adds `file` and every file it imports, directly or not, that this
// stream has not had yet, as serialized FileDescriptorProtos.
void AddFile(const pb::FileDescriptor* file, std::vector<std::string>* sent,
             r::ServerReflectionResponse* response) {
  std::deque<const pb::FileDescriptor*> todo = {file};
  while (!todo.empty()) {
    const pb::FileDescriptor* f = todo.front();
    todo.pop_front();
    if (std::find(sent->begin(), sent->end(), f->name()) != sent->end()) continue;
    sent->push_back(f->name());
    pb::FileDescriptorProto proto;
    f->CopyTo(&proto);
    proto.SerializeToString(
        response->mutable_file_descriptor_response()->add_file_descriptor_proto());
    for (int i = 0; i < f->dependency_count(); ++i) todo.push_back(f->dependency(i));
  }
}

// Reactor answers one request at a time: read, write the answer, read the
// next, until the client half-closes.
class Reactor final
    : public grpc::ServerBidiReactor<r::ServerReflectionRequest, r::ServerReflectionResponse> {
 public:
  explicit Reactor(const ReflectionService* service) : service_(service) { StartRead(&request_); }

  void OnReadDone(bool ok) override {
    if (!ok) return Finish(grpc::Status::OK);
    response_.Clear();
    service_->Answer(request_, &sent_, &response_);
    StartWrite(&response_);
  }
  void OnWriteDone(bool ok) override {
    if (!ok) return Finish(grpc::Status(grpc::StatusCode::UNAVAILABLE, "the stream broke"));
    StartRead(&request_);
  }
  void OnDone() override { delete this; }

 private:
  const ReflectionService* const service_;
  r::ServerReflectionRequest request_;
  r::ServerReflectionResponse response_;
  std::vector<std::string> sent_;
};

// Refused ends a call at once with its status.
class Refused final
    : public grpc::ServerBidiReactor<r::ServerReflectionRequest, r::ServerReflectionResponse> {
 public:
  explicit Refused(const absl::Status& status) { Finish(v1::ToGrpcStatus(status)); }
  void OnDone() override { delete this; }
};

}  // namespace

ReflectionService::ReflectionService(std::vector<std::string> services, Authenticate authenticate)
    : services_(std::move(services)), authenticate_(std::move(authenticate)) {
  // The generated files register themselves when their code is linked in;
  // using a type from each keeps the linker from dropping them.
  (void)v1::SkeletonizeRequest::descriptor();
  (void)grpc::health::v1::HealthCheckRequest::descriptor();
  (void)r::ServerReflectionRequest::descriptor();
}

grpc::ServerBidiReactor<r::ServerReflectionRequest, r::ServerReflectionResponse>*
ReflectionService::ServerReflectionInfo(grpc::CallbackServerContext* context) {
  if (absl::Status s = authenticate_(context, "ServerReflectionInfo"); !s.ok()) {
    return new Refused(s);
  }
  return new Reactor(this);
}

void ReflectionService::Answer(const r::ServerReflectionRequest& request,
                               std::vector<std::string>* sent,
                               r::ServerReflectionResponse* response) const {
  response->set_valid_host(request.host());
  *response->mutable_original_request() = request;
  const pb::DescriptorPool* pool = pb::DescriptorPool::generated_pool();
  switch (request.message_request_case()) {
    case r::ServerReflectionRequest::kFileByFilename: {
      const pb::FileDescriptor* file = pool->FindFileByName(request.file_by_filename());
      if (file == nullptr) return NotFound("file " + request.file_by_filename(), response);
      return AddFile(file, sent, response);
    }
    case r::ServerReflectionRequest::kFileContainingSymbol: {
      const pb::FileDescriptor* file =
          pool->FindFileContainingSymbol(request.file_containing_symbol());
      if (file == nullptr) return NotFound("symbol " + request.file_containing_symbol(), response);
      return AddFile(file, sent, response);
    }
    case r::ServerReflectionRequest::kFileContainingExtension: {
      const r::ExtensionRequest& e = request.file_containing_extension();
      const pb::Descriptor* type = pool->FindMessageTypeByName(e.containing_type());
      const pb::FieldDescriptor* field =
          type == nullptr ? nullptr : pool->FindExtensionByNumber(type, e.extension_number());
      if (field == nullptr) return NotFound("extension of " + e.containing_type(), response);
      return AddFile(field->file(), sent, response);
    }
    case r::ServerReflectionRequest::kAllExtensionNumbersOfType: {
      const pb::Descriptor* type = pool->FindMessageTypeByName(request.all_extension_numbers_of_type());
      if (type == nullptr) return NotFound("type " + request.all_extension_numbers_of_type(), response);
      std::vector<const pb::FieldDescriptor*> extensions;
      pool->FindAllExtensions(type, &extensions);
      r::ExtensionNumberResponse* numbers = response->mutable_all_extension_numbers_response();
      numbers->set_base_type_name(type->full_name());
      for (const pb::FieldDescriptor* f : extensions) numbers->add_extension_number(f->number());
      return;
    }
    case r::ServerReflectionRequest::kListServices:
      for (const std::string& name : services_) {
        response->mutable_list_services_response()->add_service()->set_name(name);
      }
      return;
    case r::ServerReflectionRequest::MESSAGE_REQUEST_NOT_SET:
      break;
  }
  response->mutable_error_response()->set_error_code(grpc::StatusCode::UNIMPLEMENTED);
  response->mutable_error_response()->set_error_message("unknown reflection request");
}

}  // namespace ogskel::server
