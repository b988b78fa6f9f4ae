// glean.v1.Planner: model listing, streamed GLean plans and their cancellation.
#ifndef GLEAN_SERVER_PLANNER_SERVICE_H_
#define GLEAN_SERVER_PLANNER_SERVICE_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "base/work_queue.h"
#include "glean/v1/planner.grpc.pb.h"
#include "rpc/auth.h"
#include "server/control_sessions.h"
#include "server/model_repository.h"
#include "server/plan_call.h"
#include "server/planner_proto.h"
#include "server/server_metrics.h"

namespace glean::server {

// Who a call is (a token's name, or the peer's address): the owner of the plans it starts.
using CallerOf = std::function<std::string(const grpc::ServerContextBase&)>;

struct PlannerServiceOptions {
  models::PlanLimits limits;
  int threads_per_plan = 1;  // each plan's threads; results do not depend on it
  // The most plans one caller may have queued or running at once (0: no limit).
  int max_plans_per_caller = 0;
  // The longest one plan may plan (its queue time aside); longer ends DEADLINE_EXCEEDED.
  absl::Duration max_plan_time = absl::InfiniteDuration();
  CallerOf caller_of;
  const rpc::TokenAuth* auth = nullptr;  // checks every call (Scope::kUser); must outlive it
};

// The Planner service. Reactors only check the caller's token, validate and schedule; plans run
// on the WorkQueue, Control sessions are `control`'s. A plan can be cancelled only by the caller
// that started it. Thread-safe. Owned by the server's main; the repository, scheduler, sessions,
// metrics and auth must outlive it.
class PlannerService final : public glean::v1::Planner::CallbackService {
 public:
  PlannerService(ModelRepository* repository, WorkQueue* scheduler, ControlSessions* control,
                 ServerMetrics* metrics, PlannerServiceOptions options);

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
  // Records a new call of `caller`; RESOURCE_EXHAUSTED when it has its limit already.
  absl::Status Admit(const std::string& caller, const std::shared_ptr<PlanCall>& call)
      ABSL_LOCKS_EXCLUDED(mu_);
  void Forget(const std::string& id) ABSL_LOCKS_EXCLUDED(mu_);

  struct Entry {
    std::weak_ptr<PlanCall> call;
    std::string caller;
  };

  ModelRepository* const repository_;
  WorkQueue* const scheduler_;
  ControlSessions* const control_;
  ServerMetrics* const metrics_;
  const PlannerServiceOptions options_;
  std::atomic<bool> shutting_down_{false};

  mutable absl::Mutex mu_;
  std::map<std::string, Entry> calls_ ABSL_GUARDED_BY(mu_);
  std::map<std::string, int> plans_of_caller_ ABSL_GUARDED_BY(mu_);
};

// One log line per ended plan request, on stderr.
void LogPlan(const std::string& plan_id, const std::string& model, int64_t version,
             const absl::Status& status, double queue_s, double planning_s, int iterations);

}  // namespace glean::server

#endif  // GLEAN_SERVER_PLANNER_SERVICE_H_
