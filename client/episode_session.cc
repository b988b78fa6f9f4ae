#include "client/episode_session.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "base/status_macros.h"
#include "client/internal/grpc_call_util.h"
#include "client/internal/sim_convert.h"
#include "glean/v1/simulator.grpc.pb.h"

namespace glean::client {
namespace {

namespace v1 = glean::v1;

ObservedFrame FromProto(const v1::ObservedFrame& p) {
  return {p.frame(), std::vector<double>(p.values().begin(), p.values().end()),
          p.simulated_time_s(), p.late()};
}

}  // namespace

// The stream of one episode. Owned by its session.
struct EpisodeSession::Impl {
  grpc::ClientContext context;
  std::unique_ptr<grpc::ClientReaderWriter<v1::EpisodeRequest, v1::EpisodeResponse>> stream;
  bool ended = false;
};

EpisodeSession::EpisodeSession(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

EpisodeSession::~EpisodeSession() {
  if (!impl_->ended) {
    impl_->context.TryCancel();
    impl_->stream->Finish().ok();  // CANCELLED; nothing to report
  }
}

absl::Status EpisodeSession::Close() {
  impl_->ended = true;
  return internal::FromGrpc(impl_->stream->Finish());
}

void EpisodeSession::Cancel() {
  if (impl_->ended) return;
  impl_->context.TryCancel();
  Close().IgnoreError();  // CANCELLED
}

absl::StatusOr<ObservedFrame> EpisodeSession::Step(const std::vector<double>& commands) {
  if (impl_->ended) return absl::InvalidArgumentError("step: the episode has ended");
  v1::EpisodeRequest request;
  request.mutable_step()->set_frame(last_.frame + 1);
  request.mutable_step()->mutable_command()->Add(commands.begin(), commands.end());
  v1::EpisodeResponse response;
  if (!impl_->stream->Write(request) || !impl_->stream->Read(&response)) {
    absl::Status status = Close();
    return status.ok() ? absl::InternalError("the episode stream ended without a frame") : status;
  }
  if (!response.has_frame()) {
    impl_->context.TryCancel();
    Close().IgnoreError();
    return absl::InternalError("glean-sim answered a step without a frame");
  }
  last_ = FromProto(response.frame());
  return last_;
}

absl::StatusOr<EpisodeReport> EpisodeSession::Finish() {
  if (impl_->ended) return absl::InvalidArgumentError("finish: the episode has ended");
  v1::EpisodeRequest request;
  request.mutable_finish();
  v1::EpisodeResponse response;
  if (!impl_->stream->Write(request) || !impl_->stream->Read(&response)) {
    absl::Status status = Close();
    return status.ok() ? absl::InternalError("the episode stream ended without a report") : status;
  }
  impl_->stream->WritesDone();
  GLEAN_RETURN_IF_ERROR(Close());
  if (!response.has_report())
    return absl::InternalError("glean-sim answered finish without a report");
  return internal::FromProto(response.report());
}

absl::StatusOr<std::unique_ptr<EpisodeSession>> Simulator::StartEpisode(
    const SimScene& scene, const EpisodeSettings& settings) {
  auto impl = std::make_unique<EpisodeSession::Impl>();
  internal::PrepareContext(impl_->options, settings.deadline, &impl->context);
  impl->stream = impl_->stub->RunEpisode(&impl->context);
  v1::EpisodeRequest request;
  v1::EpisodeStart* start = request.mutable_start();
  internal::ToProto(scene, start->mutable_scene());
  start->mutable_first_command()->Add(settings.first_command.begin(), settings.first_command.end());
  start->set_frames(settings.frames);
  start->set_frame_duration_s(settings.frame_duration_s);
  start->set_record_frames(settings.record_frames);
  start->set_contact_rule(settings.contact_rule == ContactRule::kSlide ? v1::CONTACT_RULE_SLIDE
                          : settings.contact_rule == ContactRule::kStall
                              ? v1::CONTACT_RULE_STALL
                              : v1::CONTACT_RULE_UNSPECIFIED);
  for (const Perturbation& p : settings.perturbations) {
    internal::ToProto(p, start->add_perturbations());
  }
  std::unique_ptr<EpisodeSession> session(new EpisodeSession(std::move(impl)));
  v1::EpisodeResponse response;
  if (!session->impl_->stream->Write(request) || !session->impl_->stream->Read(&response)) {
    absl::Status status = session->Close();
    return status.ok() ? absl::InternalError("the episode stream ended without frame 0") : status;
  }
  if (!response.has_frame()) return absl::InternalError("glean-sim answered start without a frame");
  session->last_ = FromProto(response.frame());
  return session;
}

}  // namespace glean::client
