// glean.v1.Planner: model listing, streamed GLean plans and their cancellation.
#ifndef GLEAN_SERVER_PLANNER_SERVICE_H_
#define GLEAN_SERVER_PLANNER_SERVICE_H_

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "base/work_queue.h"
#include "glean/v1/planner.grpc.pb.h"
#include "rpc/auth.h"
#include "server/control_sessions.h"
#include "server/model_repository.h"
#include "server/plan_call.h"
#include "server/planner_proto.h"
#include "server/server_metrics.h"

namespace glean::server {

// The Planner service. Reactors only check the caller's token, validate and schedule; plans run
// on the WorkQueue, Control sessions are `control`'s. Thread-safe. Owned by the server's main;
// the repository, scheduler, sessions, metrics and auth must outlive it.
class PlannerService final : public glean::v1::Planner::CallbackService {
 public:
  // Each plan runs on `threads_per_plan` threads; results do not depend on it.
  PlannerService(ModelRepository* repository, WorkQueue* scheduler, ControlSessions* control,
                 ServerMetrics* metrics, models::PlanLimits limits, int threads_per_plan,
                 const rpc::TokenAuth* auth);

  grpc::ServerUnaryReactor* ListModels(grpc::CallbackServerContext* context,
                                       const glean::v1::ListModelsRequest* request,
                                       glean::v1::ListModelsResponse* response) override;
  grpc::ServerUnaryReactor* GetModel(grpc::CallbackServerContext* context,
                                     const glean::v1::GetModelRequest* request,
                                     glean::v1::ModelInfo* response) override;
  grpc::ServerWriteReactor<glean::v1::PlanEvent>* Plan(
      grpc::CallbackServerContext* context, const glean::v1::PlanRequest* request) override;
  grpc::ServerUnaryReactor* CancelPlan(grpc::CallbackServerContext* context,
                                       const glean::v1::CancelPlanRequest* request,
                                       glean::v1::CancelPlanResponse* response) override;
  grpc::ServerBidiReactor<glean::v1::ControlRequest, glean::v1::ControlResponse>* Control(
      grpc::CallbackServerContext* context) override;

  // From now on Plan answers UNAVAILABLE; plans already accepted continue.
  void BeginShutdown();
  // Stops every accepted plan (the drain timeout passed); their streams end UNAVAILABLE.
  void StopAll() ABSL_LOCKS_EXCLUDED(mu_);
  int in_flight() const ABSL_LOCKS_EXCLUDED(mu_);

 private:
  grpc::ServerWriteReactor<glean::v1::PlanEvent>* Reject(const std::string& model,
                                                         const absl::Status& status);
  void Ended(const PlanCall& call, const PlanCall::Outcome& outcome) ABSL_LOCKS_EXCLUDED(mu_);

  ModelRepository* const repository_;
  WorkQueue* const scheduler_;
  ControlSessions* const control_;
  ServerMetrics* const metrics_;
  const models::PlanLimits limits_;
  const int threads_per_plan_;
  const rpc::TokenAuth* const auth_;
  const std::string id_prefix_;  // differs between server starts
  std::atomic<bool> shutting_down_{false};
  std::atomic<uint64_t> next_id_{1};

  mutable absl::Mutex mu_;
  std::map<std::string, std::weak_ptr<PlanCall>> calls_ ABSL_GUARDED_BY(mu_);
};

// One log line per ended plan request, on stderr.
void LogPlan(const std::string& plan_id, const std::string& model, int64_t version,
             const absl::Status& status, double queue_s, double planning_s, int iterations);

}  // namespace glean::server

#endif  // GLEAN_SERVER_PLANNER_SERVICE_H_
