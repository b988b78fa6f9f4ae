// One Plan RPC: the stream reactor that writes its events, and the planning job a planner thread
// runs for it. They share a PlanCall, so neither outlives what it touches.
#ifndef GLEAN_SERVER_PLAN_CALL_H_
#define GLEAN_SERVER_PLAN_CALL_H_

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <utility>

#include "absl/status/status.h"
#include "absl/synchronization/notification.h"
#include "absl/time/time.h"
#include "glean/v1/planner.grpc.pb.h"
#include "rpc/stream_outbox.h"
#include "server/model_repository.h"
#include "server/planner_proto.h"

namespace glean::server {

class PlanStreamReactor;

// Why a plan stopped early; the first reason recorded wins.
enum class StopReason { kNone, kClientCancelled, kCancelPlan, kDeadline, kTimeLimit, kShutdown };

// The state of one plan shared by its stream reactor (gRPC threads) and its job (a planner
// thread): the validated request, the stop request, and the outbox of stream events.
// Thread-safe. Owned jointly by shared_ptr.
class PlanCall {
 public:
  // The plan stops at `deadline` (the client's) or after planning for `max_planning`, the
  // server's bound on what one plan may spend (InfiniteDuration: none).
  PlanCall(std::string id, ServedModel model, PlanInputs inputs, absl::Time deadline,
           absl::Duration max_planning = absl::InfiniteDuration());

  const std::string& id() const { return id_; }
  const ServedModel& model() const { return model_; }

  // Asks the plan to stop; it does so before its next iteration.
  void RequestStop(StopReason reason);
  bool stop_requested() const { return stop_reason_.load() != StopReason::kNone; }

  // Sends the `accepted` event; the job's Run waits for it, so it is always the first event.
  void Accept(int queue_position);

  // What Run reports as the plan ends, just before the stream finishes.
  struct Outcome {
    absl::Status status;
    double queue_s = 0;
    double planning_s = 0;  // 0 when the plan never started
    int iterations = 0;
  };
  // Runs the plan on the calling (planner) thread, streaming progress, and finishes the stream.
  // `started(queue_s)` is called when planning starts, `ended` once at the end.
  void Run(const std::function<void(double)>& started,
           const std::function<void(const Outcome&)>& ended);

  // Outbox operations; any thread.
  void Push(glean::v1::PlanEvent event) { outbox_.Push(std::move(event)); }
  void Finish(const absl::Status& status) { outbox_.Finish(status); }

  // For the reactor.
  void Attach(PlanStreamReactor* reactor) { outbox_.Attach(reactor); }
  void OnWriteDone(bool ok);
  void Detach() { outbox_.Detach(); }

 private:
  absl::Status StopStatus(int iteration) const;

  const std::string id_;
  const ServedModel model_;
  const PlanInputs inputs_;
  const absl::Time deadline_;
  const absl::Duration max_planning_;
  const absl::Time accepted_at_;
  absl::Notification accepted_;
  std::atomic<StopReason> stop_reason_{StopReason::kNone};
  rpc::StreamOutbox<PlanStreamReactor, glean::v1::PlanEvent> outbox_;
};

// The server-streaming reactor of one Plan RPC. It only moves events from the PlanCall's outbox
// to the wire; the planning runs elsewhere. Created by the service, deletes itself in OnDone.
class PlanStreamReactor final : public grpc::ServerWriteReactor<glean::v1::PlanEvent> {
 public:
  // `call` may be null for a request rejected before planning; then Finish(status) at once.
  explicit PlanStreamReactor(std::shared_ptr<PlanCall> call);
  static PlanStreamReactor* Rejected(const grpc::Status& status);

  void OnWriteDone(bool ok) override;
  void OnCancel() override;
  void OnDone() override;

 private:
  PlanStreamReactor() = default;
  std::shared_ptr<PlanCall> call_;
};

}  // namespace glean::server

#endif  // GLEAN_SERVER_PLAN_CALL_H_
