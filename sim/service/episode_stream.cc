#include "sim/service/episode_stream.h"

#include <string>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "base/status_macros.h"
#include "rpc/status.h"
#include "sim/service/episode_log.h"
#include "sim/service/simulator_proto.h"

namespace glean::sim {
namespace {

// How often a waiting episode thread looks at the shutdown flag.
constexpr absl::Duration kPollInterval = absl::Milliseconds(50);

std::string OutcomeOf(const absl::Status& status, bool success) {
  if (!status.ok()) return rpc::OutcomeLabel(status.code());
  return success ? "success" : "failure";
}

}  // namespace

EpisodeStream::EpisodeStream(EpisodeStreamConfig config) : config_(std::move(config)) {}

void EpisodeStream::OnReadDone(bool ok) {
  absl::MutexLock lock(&mu_);
  read_ok_ = ok;
  read_done_ = true;
}

void EpisodeStream::OnWriteDone(bool ok) {
  absl::MutexLock lock(&mu_);
  write_ok_ = ok;
  write_done_ = true;
}

void EpisodeStream::OnCancel() {
  absl::MutexLock lock(&mu_);
  cancelled_ = true;
}

void EpisodeStream::Reject(const absl::Status& status) {
  config_.metrics->SteppedEpisodeOpened();
  config_.metrics->SteppedEpisodeEnded(rpc::OutcomeLabel(status.code()));
  LogEpisode("stepped", rpc::OutcomeLabel(status.code()), status, 0);
  Finish(rpc::ToGrpcStatus(status));
}

EpisodeStream::ReadResult EpisodeStream::Read() {
  {
    absl::MutexLock lock(&mu_);
    read_done_ = false;
  }
  StartRead(&request_);
  const absl::Time idle_at = absl::Now() + config_.idle_timeout;
  absl::MutexLock lock(&mu_);
  auto arrived = [this]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return read_done_ || cancelled_; };
  while (!mu_.AwaitWithTimeout(absl::Condition(&arrived), kPollInterval)) {
    if (config_.end_now->load()) return ReadResult::kEndNow;
    if (absl::Now() >= idle_at) return ReadResult::kIdle;
  }
  if (cancelled_) return ReadResult::kCancelled;
  return read_ok_ ? ReadResult::kMessage : ReadResult::kHalfClosed;
}

bool EpisodeStream::Write() {
  {
    absl::MutexLock lock(&mu_);
    write_done_ = false;
  }
  StartWrite(&response_);
  absl::MutexLock lock(&mu_);
  mu_.Await(absl::Condition(&write_done_));  // gRPC completes every write, ok or not
  return write_ok_ && !cancelled_;
}

bool EpisodeStream::SleepUntil(absl::Time until) {
  absl::MutexLock lock(&mu_);
  mu_.AwaitWithDeadline(absl::Condition(&cancelled_), until);
  return !cancelled_;
}

absl::Status EpisodeStream::EndedEarly(ReadResult why, int frame) const {
  const std::string at = absl::StrCat(" at frame ", frame, ", before finish");
  switch (why) {
    case ReadResult::kHalfClosed:
      return absl::CancelledError(absl::StrCat("the client closed the stream", at));
    case ReadResult::kCancelled:
      return absl::CancelledError(absl::StrCat("the client cancelled or left", at));
    case ReadResult::kIdle:
      return absl::DeadlineExceededError(absl::StrCat("no message for ",
                                                      absl::FormatDuration(config_.idle_timeout),
                                                      " (--episode_idle_timeout)", at));
    case ReadResult::kEndNow:
      return absl::UnavailableError(absl::StrCat("glean-sim is shutting down", at));
    case ReadResult::kMessage:
      break;
  }
  return absl::InternalError("EndedEarly without a reason");
}

absl::Status EpisodeStream::Step(SteppedEpisode& episode, const glean::v1::EpisodeStep& step,
                                 absl::Time start, int* late_steps) {
  const absl::Time arrived = absl::Now();
  const int next = episode.frame() + 1;
  if (step.frame() != next) {
    return absl::InvalidArgumentError(
        absl::StrCat("step.frame = ", step.frame(), "; the next frame is ", next));
  }
  absl::StatusOr<Proprioception> command =
      CommandFromProto(*config_.arm, step.command(), "step.command");
  if (!command.ok()) return command.status();
  absl::StatusOr<Frame> observed = episode.Step(*command);
  if (!observed.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("step: ", observed.status().message()));
  }
  config_.metrics->StepTook(absl::ToDoubleSeconds(absl::Now() - arrived));
  const double t_s = next * frame_duration_s_;
  response_.Clear();
  glean::v1::ObservedFrame* frame = response_.mutable_frame();
  ObservedFrameToProto(next, *observed, t_s, frame);
  if (config_.real_time) {
    const absl::Time due = start + absl::Seconds(t_s);
    if (arrived > due) {
      frame->set_late(true);
      ++*late_steps;
      config_.metrics->StepLate();
    } else if (!SleepUntil(due)) {
      return EndedEarly(ReadResult::kCancelled, next);
    }
  }
  if (!Write()) return EndedEarly(ReadResult::kCancelled, next);
  return absl::OkStatus();
}

absl::Status EpisodeStream::Serve() {
  if (ReadResult r = Read(); r != ReadResult::kMessage) return EndedEarly(r, 0);
  if (!request_.has_start()) {
    return absl::InvalidArgumentError("request: the first message must be start");
  }
  Proprioception first;
  absl::StatusOr<EpisodeOptions> options =
      EpisodeStartFromProto(*config_.arm, request_.start(), config_.defaults, &first);
  if (!options.ok()) return options.status();
  absl::StatusOr<Scene> scene = SceneFromProto(request_.start().scene());
  if (!scene.ok()) return scene.status();
  absl::StatusOr<std::unique_ptr<SteppedEpisode>> episode =
      SteppedEpisode::Start(*config_.arm, *scene, *options, first);
  if (!episode.ok()) return episode.status();
  frame_duration_s_ = options->frame_duration_s;
  response_.Clear();
  ObservedFrameToProto(0, (*episode)->observed(), 0, response_.mutable_frame());
  if (!Write()) return EndedEarly(ReadResult::kCancelled, 0);
  const absl::Time start = absl::Now();
  const absl::Time wall_start = start;
  int late_steps = 0;
  while (true) {
    const int frame = (*episode)->frame();
    if (ReadResult r = Read(); r != ReadResult::kMessage) return EndedEarly(r, frame);
    if (request_.has_step()) {
      GLEAN_RETURN_IF_ERROR(Step(**episode, request_.step(), start, &late_steps));
      continue;
    }
    if (request_.has_start()) {
      return absl::InvalidArgumentError(
          absl::StrCat("start: the episode has started already (at frame ", frame, ")"));
    }
    if (!request_.has_finish()) {
      return absl::InvalidArgumentError("request: none of start, step or finish is set");
    }
    absl::StatusOr<EpisodeReport> report = (*episode)->Finish();
    if (!report.ok()) return report.status();
    response_.Clear();
    ReportToProto(*report, response_.mutable_report());
    response_.mutable_report()->set_late_steps(late_steps);
    response_.mutable_report()->set_wall_time_s(absl::ToDoubleSeconds(absl::Now() - wall_start));
    config_.metrics->EpisodeRan(absl::ToDoubleSeconds(absl::Now() - wall_start),
                                report->simulated_time_s);
    if (!Write()) return EndedEarly(ReadResult::kCancelled, frame);
    success_ = report->success;
    break;
  }
  // The report is out; the client now half-closes. Anything else it sends is an error.
  switch (Read()) {
    case ReadResult::kMessage:
      return absl::InvalidArgumentError(absl::StrCat("request: a ",
                                                     request_.has_step() ? "step" : "message",
                                                     " after finish; the episode has ended"));
    default:
      return absl::OkStatus();
  }
}

void EpisodeStream::Run() {
  config_.metrics->SteppedEpisodeOpened();
  const absl::Time opened = absl::Now();
  const absl::Status status = Serve();
  config_.metrics->SteppedEpisodeEnded(OutcomeOf(status, success_));
  LogEpisode("stepped", OutcomeOf(status, success_), status,
             absl::ToDoubleSeconds(absl::Now() - opened));
  Finish(rpc::ToGrpcStatus(status));
}

}  // namespace glean::sim
