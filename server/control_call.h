// One Control RPC: an online-planning session (models/online_planner.h) driven by the messages of
// a bidirectional stream. The reactor moves messages; the session's plans run on the control
// step threads; the session registry (control_sessions.h) watches for idleness and drains.
#ifndef GLEAN_SERVER_CONTROL_CALL_H_
#define GLEAN_SERVER_CONTROL_CALL_H_

#include <atomic>
#include <functional>
#include <memory>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "base/work_queue.h"
#include "glean/v1/planner.grpc.pb.h"
#include "models/online_planner.h"
#include "rpc/stream_outbox.h"
#include "server/model_repository.h"
#include "server/planner_proto.h"
#include "server/server_metrics.h"

namespace glean::server {

class ControlReactor;

// What every session of a server shares; owned by the session registry, which outlives its
// sessions.
struct ControlEnv {
  ModelRepository* repository = nullptr;
  ServerMetrics* metrics = nullptr;
  WorkQueue* steps = nullptr;  // where the plans run (control_sessions.h)
  models::PlanLimits limits;
  absl::Duration idle_timeout = absl::Seconds(30);
  int first_plan_threads = 1;
};

// The state of one session, shared by its reactor (gRPC threads), its plan jobs (a step thread)
// and the registry (the idle watch, the drain): where the session is, its planner, and the
// outbox. Thread-safe. Owned jointly by shared_ptr; `on_closed` runs in the destructor, once the
// reactor is done and no job holds it, which is when the session's resources are free.
class ControlCall {
 public:
  ControlCall(std::string id, const ControlEnv& env, absl::Time deadline,
              std::function<void()> on_closed);
  ~ControlCall();
  ControlCall(const ControlCall&) = delete;
  ControlCall& operator=(const ControlCall&) = delete;

  const std::string& id() const { return id_; }

  // For the reactor. Attach starts the first read; `self` is what the plan jobs hold.
  void Attach(ControlReactor* reactor, const std::shared_ptr<ControlCall>& self);
  void OnReadDone(bool ok);
  void OnWriteDone(bool ok) { outbox_.OnWriteDone(ok); }
  void OnCancel();
  void Detach() { outbox_.Detach(); }

  // For the registry. Ends the session DEADLINE_EXCEEDED if it has waited for a message longer
  // than the idle timeout.
  void CheckIdle(absl::Time now) ABSL_LOCKS_EXCLUDED(mu_);
  // The server is shutting down: a waiting session ends at once, a computing one after its
  // step's reply; both UNAVAILABLE.
  void Drain() ABSL_LOCKS_EXCLUDED(mu_);
  // The drain timeout passed: the step in flight stops at its next iteration.
  void Stop();

 private:
  enum class Phase { kWaitingStart, kComputing, kWaitingObservation, kEnded };

  void HandleStart(const glean::v1::ControlStart& start, absl::Time arrived);
  void HandleObservation(const glean::v1::ControlObservation& observation, absl::Time arrived);
  absl::Status CheckObservationOrder(int frame) ABSL_LOCKS_EXCLUDED(mu_);
  // Runs `job` on a step thread; ends the session if it cannot be queued.
  void Schedule(std::function<void()> job);
  void RunStart(absl::Time arrived);
  void RunStep(const models::VecX<double>& frame, absl::Time arrived);
  // Sends a step's reply, then reads the next message (or ends the session when draining).
  void Reply(const models::OnlineStep& step, absl::Time arrived, bool opening);
  // Ends the session with `status`; the first end wins. `outcome` is the metrics label.
  void End(const absl::Status& status, const char* outcome) ABSL_LOCKS_EXCLUDED(mu_);
  bool Cancelled();
  // Ends the session after a failed plan or step.
  void EndStep(const absl::Status& status);

  const std::string id_;
  const ControlEnv env_;
  const absl::Time deadline_;  // the client's
  const absl::Time opened_at_;
  const std::function<void()> on_closed_;
  std::weak_ptr<ControlCall> self_;
  std::atomic<bool> stop_{false};   // the step in flight should stop
  std::atomic<bool> ended_{false};  // End has run
  rpc::StreamOutbox<ControlReactor, glean::v1::ControlResponse> outbox_;
  glean::v1::ControlRequest request_;  // the read in flight; touched only by its reader

  // Set by HandleStart before the first job; then touched only by the jobs, one at a time.
  ServedModel model_;
  ControlInputs inputs_;
  std::unique_ptr<models::OnlinePlanner> planner_;

  absl::Mutex mu_;
  Phase phase_ ABSL_GUARDED_BY(mu_) = Phase::kWaitingStart;
  absl::Time waiting_since_ ABSL_GUARDED_BY(mu_);
  int next_frame_ ABSL_GUARDED_BY(mu_) = 1;
  int timesteps_ ABSL_GUARDED_BY(mu_) = 0;
  bool draining_ ABSL_GUARDED_BY(mu_) = false;
  std::string model_name_ ABSL_GUARDED_BY(mu_);  // for the log line
  int64_t version_ ABSL_GUARDED_BY(mu_) = 0;
};

// The bidirectional reactor of one Control RPC. It only hands what it reads to the ControlCall
// and writes what the call's outbox holds. Created by the registry, deletes itself in OnDone.
class ControlReactor final
    : public grpc::ServerBidiReactor<glean::v1::ControlRequest, glean::v1::ControlResponse> {
 public:
  // `call` may be null for a session refused before it opened; then Finish(status) at once.
  ControlReactor(std::shared_ptr<ControlCall> call, grpc::CallbackServerContext* context);
  static ControlReactor* Rejected(const grpc::Status& status);

  void OnReadDone(bool ok) override;
  void OnWriteDone(bool ok) override;
  void OnCancel() override;
  void OnDone() override;

 private:
  ControlReactor() = default;
  std::shared_ptr<ControlCall> call_;
  grpc::CallbackServerContext* context_ = nullptr;  // gRPC's; valid until OnDone
};

}  // namespace glean::server

#endif  // GLEAN_SERVER_CONTROL_CALL_H_
