// glean.v1.PlannerAdmin: load, unload and rescan models, for admin callers (rpc/auth.h: an admin
// token, or loopback).
#ifndef GLEAN_SERVER_ADMIN_SERVICE_H_
#define GLEAN_SERVER_ADMIN_SERVICE_H_

#include <functional>
#include <string>

#include "glean/v1/planner.grpc.pb.h"
#include "rpc/auth.h"
#include "server/model_repository.h"

namespace glean::server {

// The admin service. Every call needs Scope::kAdmin; every change goes through the repository;
// `on_scan` is told of each scan (for the metrics and the log). Thread-safe. Owned by the
// server's main; the repository and auth must outlive it.
class AdminService final : public glean::v1::PlannerAdmin::CallbackService {
 public:
  AdminService(ModelRepository* repository, std::function<void(const ScanReport&)> on_scan,
               const rpc::TokenAuth* auth);

  grpc::ServerUnaryReactor* LoadModel(grpc::CallbackServerContext* context,
                                      const glean::v1::LoadModelRequest* request,
                                      glean::v1::LoadModelResponse* response) override;
  grpc::ServerUnaryReactor* UnloadModel(grpc::CallbackServerContext* context,
                                        const glean::v1::UnloadModelRequest* request,
                                        glean::v1::UnloadModelResponse* response) override;
  grpc::ServerUnaryReactor* ReloadModels(grpc::CallbackServerContext* context,
                                         const glean::v1::ReloadModelsRequest* request,
                                         glean::v1::ReloadModelsResponse* response) override;

 private:
  ModelRepository* const repository_;
  const std::function<void(const ScanReport&)> on_scan_;
  const rpc::TokenAuth* const auth_;
};

}  // namespace glean::server

#endif  // GLEAN_SERVER_ADMIN_SERVICE_H_
