// glean.v1.PlannerAdmin: load, unload and rescan models, for callers on loopback only.
#ifndef GLEAN_SERVER_ADMIN_SERVICE_H_
#define GLEAN_SERVER_ADMIN_SERVICE_H_

#include <functional>
#include <string>

#include "glean/v1/planner.grpc.pb.h"
#include "server/model_repository.h"

namespace glean::server {

// True for a gRPC peer string of a loopback or Unix-socket caller ("ipv4:127.0.0.1:5000",
// "ipv6:[::1]:5000", "unix:/path").
bool IsLoopbackPeer(const std::string& peer);

// The admin service. Every change goes through the repository; `on_scan` is told of each scan
// (for the metrics and the log). Thread-safe. Owned by the server's main; the repository must
// outlive it.
class AdminService final : public glean::v1::PlannerAdmin::CallbackService {
 public:
  AdminService(ModelRepository* repository, std::function<void(const ScanReport&)> on_scan);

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
};

}  // namespace glean::server

#endif  // GLEAN_SERVER_ADMIN_SERVICE_H_
