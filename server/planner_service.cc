#include "server/planner_service.h"

#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "base/log.h"
#include "base/quote.h"
#include "rpc/status.h"
#include "server/call_util.h"

namespace glean::server {
namespace {

// What a call the drain refuses hears, so that its client knows to try another replica.
absl::Status ShuttingDown() { return absl::UnavailableError("glean-server is shutting down"); }

}  // namespace

void LogPlan(const std::string& plan_id, const std::string& model, int64_t version,
             const absl::Status& status, double queue_s, double planning_s, int iterations) {
  std::string line = absl::StrFormat(
      "plan id=%s model=%s version=%d outcome=%s queue_s=%.3f duration_s=%.3f iterations=%d",
      plan_id.empty() ? "-" : plan_id, model.empty() ? "-" : Quote(model), version,
      rpc::OutcomeLabel(status.code()), queue_s, planning_s, iterations);
  if (!status.ok()) absl::StrAppend(&line, " error=\"", status.message(), "\"");
  LogInfo(line);
}

PlannerService::PlannerService(ModelRepository* repository, WorkQueue* scheduler,
                               ControlSessions* control, ServerMetrics* metrics,
                               PlannerServiceOptions options, const rpc::TokenAuth* auth)
    : repository_(repository),
      scheduler_(scheduler),
      control_(control),
      metrics_(metrics),
      options_(options),
      auth_(auth) {}

grpc::ServerUnaryReactor* PlannerService::ListModels(grpc::CallbackServerContext* context,
                                                     const glean::v1::ListModelsRequest*,
                                                     glean::v1::ListModelsResponse* response) {
  if (absl::Status s = auth_->Check(*context, rpc::Scope::kUser); !s.ok()) {
    return rpc::FinishUnary(context, s);
  }
  for (const auto& [name, versions] : repository_->List()) {
    absl::StatusOr<ServedModel> served = repository_->Get(name, 0);
    if (!served.ok()) continue;  // unloaded between the two calls
    ModelInfoToProto(*served, versions, response->add_models());
  }
  return rpc::FinishUnary(context, absl::OkStatus());
}

grpc::ServerUnaryReactor* PlannerService::GetModel(grpc::CallbackServerContext* context,
                                                   const glean::v1::GetModelRequest* request,
                                                   glean::v1::ModelInfo* response) {
  if (absl::Status s = auth_->Check(*context, rpc::Scope::kUser); !s.ok()) {
    return rpc::FinishUnary(context, s);
  }
  if (request->name().empty()) {
    return rpc::FinishUnary(context,
                            absl::InvalidArgumentError("name: required (the served model's name)"));
  }
  absl::StatusOr<ServedModel> served = repository_->Get(request->name(), request->version());
  if (!served.ok()) return rpc::FinishUnary(context, served.status());
  const auto listed = repository_->List();
  auto it = listed.find(request->name());
  ModelInfoToProto(*served, it == listed.end() ? std::vector<int64_t>{} : it->second, response);
  return rpc::FinishUnary(context, absl::OkStatus());
}

grpc::ServerWriteReactor<glean::v1::PlanEvent>* PlannerService::Reject(const std::string& model,
                                                                       const absl::Status& status) {
  metrics_->PlanEnded(model, rpc::OutcomeLabel(status.code()));
  LogPlan("", model, 0, status, 0, 0, 0);
  return PlanStreamReactor::Rejected(rpc::ToGrpcStatus(status));
}

grpc::ServerWriteReactor<glean::v1::PlanEvent>* PlannerService::Plan(
    grpc::CallbackServerContext* context, const glean::v1::PlanRequest* request) {
  if (absl::Status s = auth_->Check(*context, rpc::Scope::kUser); !s.ok()) return Reject("", s);
  if (shutting_down_.load()) {
    return Reject("", ShuttingDown());
  }
  if (request->model().empty()) {
    return Reject("", absl::InvalidArgumentError("model: required (the served model's name)"));
  }
  absl::StatusOr<ServedModel> served = repository_->Get(request->model(), request->version());
  if (!served.ok()) return Reject("", served.status());
  PlanInputs inputs;
  if (absl::Status s = ValidatePlanRequest(*request, *served->model, options_.limits, &inputs);
      !s.ok()) {
    return Reject(served->name, s);
  }
  inputs.options.threads = options_.threads_per_plan;
  const std::string id = RandomId();
  auto call = std::make_shared<PlanCall>(id, *served, std::move(inputs), DeadlineOf(*context),
                                         options_.max_plan_time);
  if (absl::Status s = Admit(auth_->Caller(*context), call); !s.ok()) {
    return Reject(served->name, s);
  }
  auto* reactor = new PlanStreamReactor(call);
  absl::StatusOr<int> position = scheduler_->Submit([this, call] {
    call->Run([this](double queue_s) { metrics_->PlanStarted(queue_s); },
              [this, &call](const PlanCall::Outcome& outcome) { Ended(*call, outcome); });
  });
  if (!position.ok()) {
    // A drain that began after the check above closed the queue: the same refusal as before it.
    if (position.status().code() == absl::StatusCode::kUnavailable) position = ShuttingDown();
    Forget(id);
    metrics_->PlanEnded(served->name, rpc::OutcomeLabel(position.status().code()));
    LogPlan(id, served->name, served->version, position.status(), 0, 0, 0);
    call->Finish(position.status());
    return reactor;
  }
  {
    absl::MutexLock lock(&mu_);
    metrics_->SetInFlight(static_cast<int>(calls_.size()));
  }
  metrics_->SetQueueLength(scheduler_->queued());
  call->Accept(*position);
  return reactor;
}

void PlannerService::Ended(const PlanCall& call, const PlanCall::Outcome& outcome) {
  const std::string& model = call.model().name;
  metrics_->PlanEnded(model, rpc::OutcomeLabel(outcome.status.code()));
  if (outcome.planning_s > 0) metrics_->PlanRan(model, outcome.planning_s, outcome.iterations);
  LogPlan(call.id(), model, call.model().version, outcome.status, outcome.queue_s,
          outcome.planning_s, outcome.iterations);
  Forget(call.id());
  metrics_->SetQueueLength(scheduler_->queued());
}

absl::Status PlannerService::Admit(const std::string& caller,
                                   const std::shared_ptr<PlanCall>& call) {
  absl::MutexLock lock(&mu_);
  auto it = plans_of_caller_.find(caller);
  const int plans = it == plans_of_caller_.end() ? 0 : it->second;
  if (options_.max_plans_per_caller > 0 && plans >= options_.max_plans_per_caller) {
    return absl::ResourceExhaustedError(
        absl::StrCat("caller ", Quote(caller), " has ", plans,
                     " plans queued or running, the most max_plans_per_caller (",
                     options_.max_plans_per_caller, ") allows; wait for one to end"));
  }
  ++plans_of_caller_[caller];
  calls_[call->id()] = Entry{call, caller};
  return absl::OkStatus();
}

void PlannerService::Forget(const std::string& id) {
  absl::MutexLock lock(&mu_);
  auto it = calls_.find(id);
  if (it == calls_.end()) return;
  auto owner = plans_of_caller_.find(it->second.caller);
  if (owner != plans_of_caller_.end() && --owner->second <= 0) plans_of_caller_.erase(owner);
  calls_.erase(it);
  metrics_->SetInFlight(static_cast<int>(calls_.size()));
}

grpc::ServerUnaryReactor* PlannerService::CancelPlan(grpc::CallbackServerContext* context,
                                                     const glean::v1::CancelPlanRequest* request,
                                                     glean::v1::CancelPlanResponse*) {
  if (absl::Status s = auth_->Check(*context, rpc::Scope::kUser); !s.ok()) {
    return rpc::FinishUnary(context, s);
  }
  if (request->plan_id().empty()) {
    return rpc::FinishUnary(
        context,
        absl::InvalidArgumentError("plan_id: required (the id in the plan's accepted event)"));
  }
  std::shared_ptr<PlanCall> call;
  std::string owner;
  {
    absl::MutexLock lock(&mu_);
    auto it = calls_.find(request->plan_id());
    if (it != calls_.end()) {
      call = it->second.call.lock();
      owner = it->second.caller;
    }
  }
  if (call && owner != auth_->Caller(*context)) {
    return rpc::FinishUnary(context,
                            absl::PermissionDeniedError(absl::StrCat(
                                "plan_id: plan ", Quote(request->plan_id()),
                                " was started by another caller; only its caller may cancel it")));
  }
  if (!call) {
    return rpc::FinishUnary(context,
                            absl::NotFoundError(absl::StrCat("plan_id: no queued or running plan ",
                                                             Quote(request->plan_id()))));
  }
  call->RequestStop(StopReason::kCancelPlan);
  return rpc::FinishUnary(context, absl::OkStatus());
}

grpc::ServerBidiReactor<glean::v1::ControlRequest, glean::v1::ControlResponse>*
PlannerService::Control(grpc::CallbackServerContext* context) {
  if (absl::Status s = auth_->Check(*context, rpc::Scope::kUser); !s.ok()) {
    return ControlReactor::Rejected(rpc::ToGrpcStatus(s));
  }
  return control_->Open(context);
}

void PlannerService::BeginShutdown() { shutting_down_.store(true); }

void PlannerService::StopAll() {
  absl::MutexLock lock(&mu_);
  for (auto& [id, entry] : calls_) {
    if (std::shared_ptr<PlanCall> call = entry.call.lock()) {
      call->RequestStop(StopReason::kShutdown);
    }
  }
}

int PlannerService::in_flight() const {
  absl::MutexLock lock(&mu_);
  return static_cast<int>(calls_.size());
}

}  // namespace glean::server
