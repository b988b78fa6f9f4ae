// One Plan RPC: the stream reactor that writes its events, and the planning job a planner thread
// runs for it. They share a PlanCall, so neither outlives what it touches.
#ifndef GLEAN_SERVER_PLAN_CALL_H_
#define GLEAN_SERVER_PLAN_CALL_H_

#include <atomic>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "absl/time/time.h"
#include "glean/v1/planner.grpc.pb.h"
#include "server/model_repository.h"
#include "server/planner_proto.h"

namespace glean::server {

class PlanStreamReactor;

// Why a plan stopped early; the first reason recorded wins.
enum class StopReason { kNone, kClientCancelled, kCancelPlan, kDeadline, kShutdown };

// The state of one plan shared by its stream reactor (gRPC threads) and its job (a planner
// thread): the validated request, the stop request, and the outbox of stream events with the
// one-write-in-flight rule. Thread-safe. Owned jointly by shared_ptr.
class PlanCall {
 public:
  PlanCall(std::string id, ServedModel model, PlanInputs inputs, absl::Time deadline);

  const std::string& id() const { return id_; }
  const ServedModel& model() const { return model_; }

  // Asks the plan to stop; it does so before its next iteration.
  void RequestStop(StopReason reason);
  bool stop_requested() const { return stop_reason_.load() != StopReason::kNone; }

  // Sends the `accepted` event; the job's Run waits for it, so it is always the first event.
  void Accept(int queue_position) ABSL_LOCKS_EXCLUDED(mu_);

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
  void Push(glean::v1::PlanEvent event) ABSL_LOCKS_EXCLUDED(mu_);
  void Finish(const absl::Status& status) ABSL_LOCKS_EXCLUDED(mu_);

  // For the reactor.
  void Attach(PlanStreamReactor* reactor) ABSL_LOCKS_EXCLUDED(mu_);
  void OnWriteDone(bool ok) ABSL_LOCKS_EXCLUDED(mu_);
  void Detach() ABSL_LOCKS_EXCLUDED(mu_);

 private:
  // Starts the next write, or Finish once nothing is left; never with mu_ held, since gRPC may
  // run a reaction inline.
  void Pump() ABSL_LOCKS_EXCLUDED(mu_);
  absl::Status StopStatus(int iteration) const;

  const std::string id_;
  const ServedModel model_;
  const PlanInputs inputs_;
  const absl::Time deadline_;
  const absl::Time accepted_at_;
  absl::Notification accepted_;
  std::atomic<StopReason> stop_reason_{StopReason::kNone};

  absl::Mutex mu_;
  PlanStreamReactor* reactor_ ABSL_GUARDED_BY(mu_) = nullptr;
  std::deque<glean::v1::PlanEvent> pending_ ABSL_GUARDED_BY(mu_);
  glean::v1::PlanEvent writing_event_;  // the write in flight; touched only by its writer
  bool write_in_flight_ ABSL_GUARDED_BY(mu_) = false;
  bool client_gone_ ABSL_GUARDED_BY(mu_) = false;
  std::optional<grpc::Status> final_status_ ABSL_GUARDED_BY(mu_);
  bool finish_called_ ABSL_GUARDED_BY(mu_) = false;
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
