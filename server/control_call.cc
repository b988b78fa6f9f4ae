#include "server/control_call.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "base/log.h"
#include "base/quote.h"

namespace glean::server {
namespace {

namespace v1 = glean::v1;

// Session outcomes, the values of glean_control_sessions_total{outcome}.
constexpr char kFinished[] = "finished";
constexpr char kCancelled[] = "cancelled";
constexpr char kTimedOut[] = "timed_out";
constexpr char kError[] = "error";
constexpr char kDrained[] = "drained";

// The client's deadline passes on its clock a little before the server's copy (counted from the
// request's arrival), so the client's cancel may arrive first: a cancel this close to the
// deadline is the deadline's.
constexpr absl::Duration kDeadlineSlack = absl::Milliseconds(250);

bool IsProgress(const v1::ControlResponse& r) { return r.has_progress(); }

}  // namespace

ControlCall::ControlCall(std::string id, const ControlEnv& env, absl::Time deadline,
                         std::function<void()> on_closed)
    : id_(std::move(id)),
      env_(env),
      deadline_(deadline),
      opened_at_(absl::Now()),
      on_closed_(std::move(on_closed)),
      outbox_(IsProgress) {
  absl::MutexLock lock(&mu_);
  waiting_since_ = opened_at_;
}

ControlCall::~ControlCall() {
  planner_.reset();  // before the model it refers to
  if (on_closed_) on_closed_();
}

void ControlCall::Attach(ControlReactor* reactor, const std::shared_ptr<ControlCall>& self) {
  self_ = self;
  outbox_.Attach(reactor);
  outbox_.StartRead(&request_);
}

void ControlCall::OnReadDone(bool ok) {
  const absl::Time arrived = absl::Now();
  if (!ok) {
    // The client closed its side of the stream without a finish.
    End(absl::OkStatus(), kFinished);
    return;
  }
  switch (request_.request_case()) {
    case v1::ControlRequest::kStart:
      HandleStart(request_.start(), arrived);
      return;
    case v1::ControlRequest::kObservation:
      HandleObservation(request_.observation(), arrived);
      return;
    case v1::ControlRequest::kFinish:
      End(absl::OkStatus(), kFinished);
      return;
    case v1::ControlRequest::REQUEST_NOT_SET:
      break;
  }
  End(absl::InvalidArgumentError("request: empty; set start, observation or finish"), kError);
}

void ControlCall::HandleStart(const v1::ControlStart& start, absl::Time arrived) {
  bool started = false;
  {
    absl::MutexLock lock(&mu_);
    started = phase_ != Phase::kWaitingStart;
    if (!started) phase_ = Phase::kComputing;
  }
  if (started) {
    End(absl::FailedPreconditionError(
            absl::StrCat("start: session ", id_, " has already started; send observations")),
        kError);
    return;
  }
  if (start.model().empty()) {
    End(absl::InvalidArgumentError("start.model: required (the served model's name)"), kError);
    return;
  }
  if (env_.repository->List().count(start.model()) == 0) {
    End(absl::NotFoundError(
            absl::StrCat("start.model = ", Quote(start.model()), ": no such model")),
        kError);
    return;
  }
  absl::StatusOr<ServedModel> served = env_.repository->Get(start.model(), start.version());
  if (!served.ok()) {
    End(absl::Status(served.status().code(), absl::StrCat("start.", served.status().message())),
        kError);
    return;
  }
  model_ = *std::move(served);
  {
    absl::MutexLock lock(&mu_);
    model_name_ = model_.name;
    version_ = model_.version;
    timesteps_ = model_.model->spec.timesteps;
  }
  if (absl::Status s = ValidateControlStart(start, *model_.model, env_.limits, &inputs_); !s.ok()) {
    End(s, kError);
    return;
  }
  // The first plan, what a robot waits for before it moves, on every planner thread (as many as
  // its candidate shards use); every later step on one (OnlinePlanOptions::step_threads), the
  // sessions side by side using the cores instead. Plans do not depend on the threads.
  inputs_.options.first.threads = env_.first_plan_threads;
  inputs_.options.step_threads = 1;
  v1::ControlResponse response;
  v1::ControlAccepted* a = response.mutable_accepted();
  a->set_session_id(id_);
  a->set_model(model_.name);
  a->set_version(model_.version);
  a->set_timesteps(model_.model->spec.timesteps);
  outbox_.Push(std::move(response));
  Schedule([this, arrived] { RunStart(arrived); });
}

absl::Status ControlCall::CheckObservationOrder(int frame) {
  absl::MutexLock lock(&mu_);
  // Ended while the observation was on its way (idle, drain): its End stands.
  if (phase_ == Phase::kEnded) return absl::CancelledError("the session has ended");
  if (phase_ == Phase::kWaitingStart) {
    return absl::FailedPreconditionError(
        "observation: the session has not started; the first message must be start");
  }
  if (next_frame_ >= timesteps_) {
    return absl::FailedPreconditionError(absl::StrCat("observation.frame = ", frame,
                                                      ": the last frame (", timesteps_ - 1,
                                                      ") has been observed; send finish"));
  }
  if (frame < next_frame_) {
    return absl::InvalidArgumentError(absl::StrCat("observation.frame = ", frame, "; expected ",
                                                   next_frame_, " (frame ", frame,
                                                   " was observed already)"));
  }
  if (frame > next_frame_) {
    return absl::InvalidArgumentError(absl::StrCat("observation.frame = ", frame, "; expected ",
                                                   next_frame_, " (frames are observed in order)"));
  }
  phase_ = Phase::kComputing;
  return absl::OkStatus();
}

void ControlCall::HandleObservation(const v1::ControlObservation& observation, absl::Time arrived) {
  if (absl::Status s = CheckObservationOrder(observation.frame()); !s.ok()) {
    End(s, kError);
    return;
  }
  models::VecX<double> frame;
  if (absl::Status s = ValidateObservationValues(observation, *model_.model, &frame); !s.ok()) {
    End(s, kError);
    return;
  }
  Schedule([this, frame = std::move(frame), arrived] { RunStep(frame, arrived); });
}

void ControlCall::Schedule(std::function<void()> job) {
  std::shared_ptr<ControlCall> self = self_.lock();
  absl::StatusOr<int> queued = env_.steps->Submit([self, job = std::move(job)] { job(); });
  // The step queue has room for every session (control_sessions.h); only a server that has
  // stopped accepting work could refuse one.
  if (!queued.ok()) {
    End(queued.status(),
        queued.status().code() == absl::StatusCode::kUnavailable ? kDrained : kError);
  }
}

bool ControlCall::Cancelled() {
  if (absl::Now() >= deadline_) stop_.store(true);
  return stop_.load();
}

void ControlCall::EndStep(const absl::Status& status) {
  // A stop asked for by the client's cancel, the drain or the idle watch has ended the session
  // already, and this End is ignored; the client's deadline may pass before gRPC reports it.
  if (status.code() == absl::StatusCode::kCancelled && stop_.load() &&
      absl::Now() + kDeadlineSlack >= deadline_) {
    End(absl::DeadlineExceededError(absl::StrCat("session ", id_, ": the deadline passed")),
        kTimedOut);
    return;
  }
  End(status, status.code() == absl::StatusCode::kCancelled ? kCancelled : kError);
}

void ControlCall::RunStart(absl::Time arrived) {
  const models::NetworkSpec& spec = model_.model->spec;
  auto progress = [this, &spec](const models::PlanProgress& p) {
    v1::ControlResponse response;
    PlanProgressToProto(p, spec, response.mutable_progress());
    outbox_.Push(std::move(response));
    return !stop_.load();
  };
  absl::StatusOr<std::unique_ptr<models::OnlinePlanner>> started = models::OnlinePlanner::Start(
      *model_.model, inputs_.first_frame, inputs_.goal, inputs_.options, inputs_.limits, progress,
      [this] { return Cancelled(); });
  if (!started.ok()) {
    EndStep(started.status());
    return;
  }
  planner_ = *std::move(started);
  Reply(planner_->last(), arrived, /*opening=*/true);
}

void ControlCall::RunStep(const models::VecX<double>& frame, absl::Time arrived) {
  absl::StatusOr<models::OnlineStep> step =
      planner_->Observe(frame, [this] { return Cancelled(); });
  if (!step.ok()) {
    EndStep(step.status());
    return;
  }
  Reply(*step, arrived, /*opening=*/false);
}

void ControlCall::Reply(const models::OnlineStep& step, absl::Time arrived, bool opening) {
  const double step_s = absl::ToDoubleSeconds(absl::Now() - arrived);
  // The step deadline is the observations' (the opening is a full plan made before the robot
  // moves), and so is the step-duration histogram.
  const bool missed = !opening && inputs_.step_deadline > absl::ZeroDuration() &&
                      step_s > absl::ToDoubleSeconds(inputs_.step_deadline);
  if (!opening) env_.metrics->ControlStepRan(step_s, missed);
  v1::ControlResponse response;
  v1::ControlStep* s = response.mutable_step();
  ControlStepToProto(step, model_.model->spec, inputs_.commands_ahead, inputs_.include_plan, s);
  s->set_step_time_s(step_s);
  s->set_deadline_missed(missed);
  outbox_.Push(std::move(response));
  bool drain = false;
  {
    absl::MutexLock lock(&mu_);
    next_frame_ = step.frame + 1;
    drain = draining_;
    if (phase_ == Phase::kComputing) {
      phase_ = Phase::kWaitingObservation;
      waiting_since_ = absl::Now();
    }
  }
  if (drain) {
    End(absl::UnavailableError(absl::StrCat("the server is shutting down; session ", id_,
                                            " ended after frame ", step.frame)),
        kDrained);
    return;
  }
  outbox_.StartRead(&request_);
}

void ControlCall::OnCancel() {
  // gRPC cancels the call itself when the client's deadline passes.
  if (absl::Now() + kDeadlineSlack >= deadline_) {
    End(absl::DeadlineExceededError(absl::StrCat("session ", id_, ": the deadline passed")),
        kTimedOut);
  } else {
    End(absl::CancelledError(absl::StrCat("session ", id_, ": the client cancelled")), kCancelled);
  }
  stop_.store(true);
}

void ControlCall::CheckIdle(absl::Time now) {
  {
    absl::MutexLock lock(&mu_);
    const bool waiting = phase_ == Phase::kWaitingStart || phase_ == Phase::kWaitingObservation;
    if (!waiting || now - waiting_since_ < env_.idle_timeout) return;
  }
  End(absl::DeadlineExceededError(absl::StrCat("session ", id_, ": no message for ",
                                               absl::FormatDuration(env_.idle_timeout),
                                               " (--control_idle_timeout)")),
      kTimedOut);
}

void ControlCall::Drain() {
  {
    absl::MutexLock lock(&mu_);
    draining_ = true;
    if (phase_ == Phase::kComputing) return;  // Reply ends it
  }
  End(absl::UnavailableError(absl::StrCat("the server is shutting down; session ", id_, " ended")),
      kDrained);
}

void ControlCall::Stop() {
  End(absl::UnavailableError(
          absl::StrCat("the server is shutting down; session ", id_, " stopped during a step")),
      kDrained);
  stop_.store(true);
}

void ControlCall::End(const absl::Status& status, const char* outcome) {
  if (ended_.exchange(true)) return;
  int frames = 0;
  std::string model;
  int64_t version = 0;
  {
    absl::MutexLock lock(&mu_);
    phase_ = Phase::kEnded;
    frames = next_frame_ - 1;
    model = model_name_;
    version = version_;
  }
  env_.metrics->ControlSessionEnded(outcome);
  std::string line = absl::StrFormat(
      "control id=%s model=%s version=%d outcome=%s status=%s frames=%d duration_s=%.3f", id_,
      model.empty() ? "-" : Quote(model), version, outcome, absl::StatusCodeToString(status.code()),
      frames, absl::ToDoubleSeconds(absl::Now() - opened_at_));
  // Caller strings in the message are escaped where it is made.
  if (!status.ok()) absl::StrAppend(&line, " error=\"", status.message(), "\"");
  LogInfo(line);
  // Last: a client that has its status sees the metrics and the log line of its session.
  outbox_.Finish(status);
}

ControlReactor::ControlReactor(std::shared_ptr<ControlCall> call,
                               grpc::CallbackServerContext* context)
    : call_(std::move(call)), context_(context) {
  call_->Attach(this, call_);
}

ControlReactor* ControlReactor::Rejected(const grpc::Status& status) {
  auto* reactor = new ControlReactor();
  reactor->Finish(status);
  return reactor;
}

void ControlReactor::OnReadDone(bool ok) {
  // A read fails both when the client closes its side and when the call is cancelled; only the
  // first is a clean end.
  if (!ok && context_->IsCancelled()) {
    call_->OnCancel();
    return;
  }
  call_->OnReadDone(ok);
}
void ControlReactor::OnWriteDone(bool ok) { call_->OnWriteDone(ok); }

void ControlReactor::OnCancel() {
  if (call_) call_->OnCancel();
}

void ControlReactor::OnDone() {
  if (call_) call_->Detach();
  delete this;
}

}  // namespace glean::server
