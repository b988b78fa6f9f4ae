#include "sim/service/simulator_service.h"

#include <atomic>
#include <cstdio>
#include <memory>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "rpc/status.h"
#include "rpc/stream_outbox.h"
#include "sim/sequence_generator.h"
#include "sim/service/episode_log.h"
#include "sim/service/episode_stream.h"
#include "sim/service/simulator_proto.h"

namespace glean::sim {
namespace {

// What generating the demonstrations of one GenerateDemonstrations call needs.
struct DemonstrationJob {
  const ArmModel* arm;
  const DemoOptions* demo;
  WorkQueue* queue;
  SimMetrics* metrics;
  const std::atomic<bool>* shutting_down;
  int count;
  uint64_t seed;
};

class DemonstrationReactor;

// One GenerateDemonstrations call, shared by its reactor and the jobs that generate its
// demonstrations (one each). Thread-safe (the outbox is; the job is constant).
struct DemonstrationCall {
  explicit DemonstrationCall(const DemonstrationJob& job) : job(job) {}

  const DemonstrationJob job;
  // Nothing is coalesced: each job waits until its events are written (WaitWritten), so a slow
  // reader slows the job rather than filling memory.
  rpc::StreamOutbox<DemonstrationReactor, glean::v1::DemonstrationEvent> outbox{nullptr};
};

// The write reactor of one GenerateDemonstrations call: it only moves the call's events to the
// wire. Created by the service, deletes itself in OnDone.
class DemonstrationReactor final : public grpc::ServerWriteReactor<glean::v1::DemonstrationEvent> {
 public:
  explicit DemonstrationReactor(std::shared_ptr<DemonstrationCall> call) : call_(std::move(call)) {
    call_->outbox.Attach(this);
  }

  void OnWriteDone(bool ok) override { call_->outbox.OnWriteDone(ok); }
  void OnDone() override {
    call_->outbox.Detach();
    delete this;
  }

 private:
  const std::shared_ptr<DemonstrationCall> call_;
};

// Generates demonstration i and writes it with its progress event. CANCELLED when the client
// has left.
absl::Status SendDemonstration(DemonstrationCall& call, int i) {
  const DemonstrationJob& job = call.job;
  int rejected = 0;
  absl::StatusOr<GeneratedSequence> generated =
      GenerateSequence(*job.arm, job.seed, /*split=*/0, i, SceneSpread(), *job.demo, &rejected);
  if (!generated.ok()) return generated.status();
  const ArmSequence& sequence = generated->sequence;
  glean::v1::DemonstrationEvent event;
  glean::v1::Demonstration* d = event.mutable_demonstration();
  d->set_index(i);
  SceneToProto(sequence.scene, d->mutable_scene());
  FramesToProto(sequence.frames, d->mutable_trajectory());
  d->set_grasp_frame(sequence.grasp_frame);
  d->set_last_moving_frame(sequence.last_moving_frame);
  ReportToProto(generated->report, d->mutable_report());
  job.metrics->DemonstrationsGenerated(1);
  glean::v1::DemonstrationEvent progress;
  progress.mutable_progress()->set_done(i + 1);
  progress.mutable_progress()->set_total(job.count);
  if (!call.outbox.Push(std::move(event)) || !call.outbox.Push(std::move(progress)) ||
      !call.outbox.WaitWritten()) {
    return absl::CancelledError(absl::StrCat("the client left after ", i + 1, " of ", job.count));
  }
  return absl::OkStatus();
}

// Generates and sends demonstration i; then demonstration i + 1 goes to the back of the queue, so
// a long request shares the episode threads with the ExecutePlan calls that arrive meanwhile
// (when the queue is full it goes on here). Finishes the stream after the last one or an error.
void GenerateDemonstrationsFrom(const std::shared_ptr<DemonstrationCall>& call, int i) {
  const DemonstrationJob& job = call->job;
  for (;; ++i) {
    absl::Status status;
    if (job.shutting_down->load()) {
      status = absl::UnavailableError(
          absl::StrCat("glean-sim is shutting down; ", i, " of ", job.count, " were sent"));
    } else {
      status = SendDemonstration(*call, i);
    }
    if (!status.ok() || i + 1 == job.count) {
      call->outbox.Finish(status);
      return;
    }
    const absl::StatusOr<int> queued =
        job.queue->Submit([call, i] { GenerateDemonstrationsFrom(call, i + 1); });
    job.metrics->SetQueueLength(job.queue->queued());
    if (queued.ok()) return;
  }
}

}  // namespace

SimulatorService::SimulatorService(WorkQueue* queue, WorkQueue* episodes, SimMetrics* metrics,
                                   SimServiceOptions options, const rpc::TokenAuth* auth)
    : queue_(queue),
      episodes_(episodes),
      metrics_(metrics),
      options_(std::move(options)),
      auth_(auth) {}

grpc::ServerUnaryReactor* SimulatorService::Describe(grpc::CallbackServerContext* context,
                                                     const glean::v1::DescribeRequest*,
                                                     glean::v1::SimulatorDescription* response) {
  if (absl::Status s = auth_->Check(*context, rpc::Scope::kUser); !s.ok()) {
    return rpc::FinishUnary(context, s);
  }
  DescribeToProto(arm_, options_.demo.episode, response);
  return rpc::FinishUnary(context, absl::OkStatus());
}

grpc::ServerUnaryReactor* SimulatorService::ExecutePlan(
    grpc::CallbackServerContext* context, const glean::v1::ExecutePlanRequest* request,
    glean::v1::EpisodeReport* response) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  auto reject = [&](const absl::Status& status) {
    metrics_->EpisodeEnded(rpc::OutcomeLabel(status.code()));
    LogEpisode("execute", rpc::OutcomeLabel(status.code()), status, 0);
    reactor->Finish(rpc::ToGrpcStatus(status));
    return reactor;
  };
  if (absl::Status s = auth_->Check(*context, rpc::Scope::kUser); !s.ok()) return reject(s);
  if (shutting_down_.load()) return reject(absl::UnavailableError("glean-sim is shutting down"));
  absl::StatusOr<ExecuteInputs> inputs =
      ValidateExecutePlanRequest(arm_, *request, options_.demo.episode);
  if (!inputs.ok()) return reject(inputs.status());
  absl::StatusOr<int> queued =
      queue_->Submit([this, context, reactor, response, in = *std::move(inputs)] {
        const absl::Time start = absl::Now();
        // Asked before every frame, the first included: a queued episode whose client has left,
        // or one still queued or running when the drain times out, stops instead of running on.
        auto interrupted = [this, context](int frame) -> absl::Status {
          if (end_episodes_.load()) {
            return absl::UnavailableError(absl::StrCat(
                "glean-sim is shutting down; the episode stopped before frame ", frame));
          }
          if (context->IsCancelled()) {
            return absl::CancelledError(
                absl::StrCat("the client left; the episode stopped before frame ", frame));
          }
          return absl::OkStatus();
        };
        absl::StatusOr<EpisodeReport> report =
            sim::ExecutePlan(arm_, in.scene, in.plan, in.options, interrupted);
        const double wall_s = absl::ToDoubleSeconds(absl::Now() - start);
        if (!report.ok()) {
          metrics_->EpisodeEnded(rpc::OutcomeLabel(report.status().code()));
          LogEpisode("execute", rpc::OutcomeLabel(report.status().code()), report.status(), wall_s);
          reactor->Finish(rpc::ToGrpcStatus(report.status()));
          return;
        }
        ReportToProto(*report, response);
        response->set_wall_time_s(wall_s);
        metrics_->EpisodeRan(wall_s, report->simulated_time_s);
        metrics_->EpisodeEnded(report->success ? "success" : "failure");
        LogEpisode("execute", report->success ? "success" : "failure", absl::OkStatus(), wall_s);
        metrics_->SetQueueLength(queue_->queued());
        reactor->Finish(grpc::Status::OK);
      });
  if (!queued.ok()) return reject(queued.status());
  metrics_->SetQueueLength(queue_->queued());
  return reactor;
}

grpc::ServerWriteReactor<glean::v1::DemonstrationEvent>* SimulatorService::GenerateDemonstrations(
    grpc::CallbackServerContext* context, const glean::v1::GenerateDemonstrationsRequest* request) {
  auto call = std::make_shared<DemonstrationCall>(DemonstrationJob{
      &arm_, &options_.demo, queue_, metrics_, &shutting_down_, request->count(), request->seed()});
  auto* reactor = new DemonstrationReactor(call);
  if (absl::Status s = auth_->Check(*context, rpc::Scope::kUser); !s.ok()) {
    call->outbox.Finish(s);
    return reactor;
  }
  const int count = request->count();
  if (count < 1 || count > options_.max_demonstrations) {
    call->outbox.Finish(absl::InvalidArgumentError(
        absl::StrCat("count = ", count, "; need 1..", options_.max_demonstrations)));
    return reactor;
  }
  if (shutting_down_.load()) {
    call->outbox.Finish(absl::UnavailableError("glean-sim is shutting down"));
    return reactor;
  }
  absl::StatusOr<int> queued = queue_->Submit([call] { GenerateDemonstrationsFrom(call, 0); });
  metrics_->SetQueueLength(queue_->queued());
  if (!queued.ok()) call->outbox.Finish(queued.status());
  return reactor;
}

grpc::ServerBidiReactor<glean::v1::EpisodeRequest, glean::v1::EpisodeResponse>*
SimulatorService::RunEpisode(grpc::CallbackServerContext* context) {
  EpisodeStreamConfig config;
  config.arm = &arm_;
  config.defaults = options_.demo.episode;
  config.idle_timeout = options_.episode_idle_timeout;
  config.real_time = options_.real_time;
  config.metrics = metrics_;
  config.end_now = &end_episodes_;
  auto* stream = new EpisodeStream(std::move(config));
  if (absl::Status s = auth_->Check(*context, rpc::Scope::kUser); !s.ok()) {
    stream->Reject(s);
    return stream;
  }
  if (shutting_down_.load()) {
    stream->Reject(absl::UnavailableError("glean-sim is shutting down"));
    return stream;
  }
  absl::StatusOr<int> queued = episodes_->Submit([stream] { stream->Run(); });
  if (!queued.ok()) {
    stream->Reject(queued.status().code() == absl::StatusCode::kResourceExhausted
                       ? absl::ResourceExhaustedError(absl::StrCat(
                             "all ", episodes_->workers(), " episodes (--max_episodes) are open"))
                       : queued.status());
  }
  return stream;
}

}  // namespace glean::sim
