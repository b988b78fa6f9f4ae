#include "server/admin_service.h"

#include <utility>

#include "rpc/status.h"

namespace glean::server {

AdminService::AdminService(ModelRepository* repository,
                           std::function<void(const ScanReport&)> on_scan,
                           const rpc::TokenAuth* auth)
    : repository_(repository), on_scan_(std::move(on_scan)), auth_(auth) {}

grpc::ServerUnaryReactor* AdminService::LoadModel(grpc::CallbackServerContext* context,
                                                  const glean::v1::LoadModelRequest* request,
                                                  glean::v1::LoadModelResponse* response) {
  if (absl::Status s = auth_->Check(*context, rpc::Scope::kAdmin); !s.ok())
    return rpc::FinishUnary(context, s);
  ScanReport report;
  absl::StatusOr<std::vector<int64_t>> versions = repository_->Load(request->name(), &report);
  on_scan_(report);
  if (!versions.ok()) return rpc::FinishUnary(context, versions.status());
  for (int64_t v : *versions) response->add_versions(v);
  return rpc::FinishUnary(context, absl::OkStatus());
}

grpc::ServerUnaryReactor* AdminService::UnloadModel(grpc::CallbackServerContext* context,
                                                    const glean::v1::UnloadModelRequest* request,
                                                    glean::v1::UnloadModelResponse*) {
  if (absl::Status s = auth_->Check(*context, rpc::Scope::kAdmin); !s.ok())
    return rpc::FinishUnary(context, s);
  absl::Status status = repository_->Unload(request->name());
  if (status.ok()) on_scan_(ScanReport{});
  return rpc::FinishUnary(context, status);
}

grpc::ServerUnaryReactor* AdminService::ReloadModels(grpc::CallbackServerContext* context,
                                                     const glean::v1::ReloadModelsRequest*,
                                                     glean::v1::ReloadModelsResponse* response) {
  if (absl::Status s = auth_->Check(*context, rpc::Scope::kAdmin); !s.ok())
    return rpc::FinishUnary(context, s);
  const ScanReport report = repository_->Scan();
  on_scan_(report);
  for (const std::string& s : report.loaded) response->add_loaded(s);
  for (const std::string& s : report.removed) response->add_removed(s);
  for (const std::string& s : report.failed) response->add_failed(s);
  return rpc::FinishUnary(context, absl::OkStatus());
}

}  // namespace glean::server
