#include "server/plan_call.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "rpc/status.h"

namespace glean::server {
namespace {

// A client that reads slower than the plan progresses gets its progress coalesced beyond this
// many waiting events, so a slow reader cannot grow the server's memory.
constexpr size_t kMaxPendingEvents = 8;

}  // namespace

PlanCall::PlanCall(std::string id, ServedModel model, PlanInputs inputs, absl::Time deadline,
                   absl::Duration max_planning)
    : id_(std::move(id)),
      model_(std::move(model)),
      inputs_(std::move(inputs)),
      deadline_(deadline),
      max_planning_(max_planning),
      accepted_at_(absl::Now()),
      outbox_([](const glean::v1::PlanEvent& e) { return e.has_progress(); }, kMaxPendingEvents) {}

void PlanCall::RequestStop(StopReason reason) {
  StopReason none = StopReason::kNone;
  stop_reason_.compare_exchange_strong(none, reason);
}

absl::Status PlanCall::StopStatus(int iteration) const {
  const std::string when = absl::StrCat(" after iteration ", iteration);
  switch (stop_reason_.load()) {
    case StopReason::kClientCancelled:
      // gRPC cancels the call itself when the client's deadline passes.
      if (absl::Now() >= deadline_) {
        return absl::DeadlineExceededError(absl::StrCat("the deadline passed", when));
      }
      return absl::CancelledError(absl::StrCat("the client cancelled plan ", id_, when));
    case StopReason::kCancelPlan:
      return absl::CancelledError(absl::StrCat("plan ", id_, " was cancelled by CancelPlan", when));
    case StopReason::kDeadline:
      return absl::DeadlineExceededError(absl::StrCat("the deadline passed", when));
    case StopReason::kTimeLimit:
      return absl::DeadlineExceededError(absl::StrCat("plan ", id_, " planned for max_plan_time (",
                                                      absl::FormatDuration(max_planning_),
                                                      "), the most this server allows", when));
    case StopReason::kShutdown:
      return absl::UnavailableError(
          absl::StrCat("the server is shutting down and stopped plan ", id_, when));
    case StopReason::kNone:
      break;
  }
  return absl::CancelledError(absl::StrCat("plan ", id_, " stopped", when));
}

void PlanCall::Accept(int queue_position) {
  glean::v1::PlanEvent event;
  glean::v1::PlanAccepted* a = event.mutable_accepted();
  a->set_plan_id(id_);
  a->set_queue_position(queue_position);
  a->set_model(model_.name);
  a->set_version(model_.version);
  Push(std::move(event));
  accepted_.Notify();
}

void PlanCall::Run(const std::function<void(double)>& started,
                   const std::function<void(const Outcome&)>& ended) {
  accepted_.WaitForNotification();
  Outcome outcome;
  const absl::Time start = absl::Now();
  outcome.queue_s = absl::ToDoubleSeconds(start - accepted_at_);
  if (stop_requested()) {
    outcome.status = StopStatus(0);
    ended(outcome);
    Finish(outcome.status);
    return;
  }
  started(outcome.queue_s);
  const models::NetworkSpec& spec = model_.model->spec;
  int iterations_done = 0;
  auto progress = [&](const models::PlanProgress& p) {
    iterations_done = p.iteration;
    glean::v1::PlanEvent event;
    PlanProgressToProto(p, spec, event.mutable_progress());
    Push(std::move(event));
    return !stop_requested();
  };
  auto cancelled = [&] {
    if (absl::Now() >= deadline_) RequestStop(StopReason::kDeadline);
    if (absl::Now() - start >= max_planning_) RequestStop(StopReason::kTimeLimit);
    return stop_requested();
  };
  absl::StatusOr<models::PlanResult> result =
      models::Plan(*model_.model, inputs_.initial, inputs_.goal, inputs_.options, inputs_.limits,
                   progress, cancelled);
  outcome.planning_s = absl::ToDoubleSeconds(absl::Now() - start);
  if (result.ok()) {
    outcome.iterations = result->iterations;
    glean::v1::PlanEvent event;
    glean::v1::PlanResult* r = event.mutable_result();
    PlanResultToProto(*result, spec, inputs_.options.all_candidates, r);
    r->set_plan_id(id_);
    r->set_wall_time_s(outcome.planning_s);
    r->set_queue_time_s(outcome.queue_s);
    r->set_model(model_.name);
    r->set_version(model_.version);
    r->set_seed(inputs_.options.seed);
    Push(std::move(event));
  } else {
    outcome.iterations = iterations_done;
    outcome.status = result.status().code() == absl::StatusCode::kCancelled && stop_requested()
                         ? StopStatus(iterations_done)
                         : result.status();
  }
  ended(outcome);
  Finish(outcome.status);
}

void PlanCall::OnWriteDone(bool ok) {
  if (!outbox_.OnWriteDone(ok)) RequestStop(StopReason::kClientCancelled);
}

PlanStreamReactor::PlanStreamReactor(std::shared_ptr<PlanCall> call) : call_(std::move(call)) {
  call_->Attach(this);
}

PlanStreamReactor* PlanStreamReactor::Rejected(const grpc::Status& status) {
  auto* reactor = new PlanStreamReactor();
  reactor->Finish(status);
  return reactor;
}

void PlanStreamReactor::OnWriteDone(bool ok) { call_->OnWriteDone(ok); }

void PlanStreamReactor::OnCancel() {
  if (call_) call_->RequestStop(StopReason::kClientCancelled);
}

void PlanStreamReactor::OnDone() {
  if (call_) call_->Detach();
  delete this;
}

}  // namespace glean::server
