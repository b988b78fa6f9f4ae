#include "client/control_session.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "base/status_macros.h"
#include "client/internal/grpc_call_util.h"
#include "client/internal/planner_convert.h"
#include "glean/v1/planner.grpc.pb.h"

namespace glean::client {
namespace {

namespace v1 = glean::v1;

}  // namespace

// The stream of one session. Owned by its session; the channel is shared with the Planner, so
// a session may outlive it.
struct ControlSession::Impl {
  std::shared_ptr<grpc::Channel> channel;
  grpc::ClientContext context;
  std::unique_ptr<grpc::ClientReaderWriter<v1::ControlRequest, v1::ControlResponse>> stream;
  std::string session_id;
  bool ended = false;

  // The stream's status; the session is over.
  absl::Status Close() {
    ended = true;
    return internal::FromGrpc(stream->Finish());
  }

  // Writes `request` and reads up to the next step, skipping the rest (accepted: its id is kept;
  // progress). An error, or a stream that ends first, ends the session.
  absl::StatusOr<ControlStep> Exchange(const v1::ControlRequest& request, const char* what) {
    if (!stream->Write(request)) return Ended(what);
    v1::ControlResponse response;
    while (stream->Read(&response)) {
      if (response.has_accepted()) session_id = response.accepted().session_id();
      if (response.has_step()) return internal::FromProto(response.step());
    }
    return Ended(what);
  }

  absl::Status Ended(const char* what) {
    GLEAN_RETURN_IF_ERROR(Close());
    return absl::InternalError(absl::StrCat("the control stream ended without the step of ", what));
  }
};

ControlSession::ControlSession(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

ControlSession::~ControlSession() { Cancel(); }

const std::string& ControlSession::session_id() const { return impl_->session_id; }

absl::StatusOr<ControlStep> ControlSession::Observe(const std::vector<double>& frame) {
  if (impl_->ended) {
    return absl::FailedPreconditionError(
        absl::StrCat("observe: session ", impl_->session_id, " has ended"));
  }
  v1::ControlRequest request;
  v1::ControlObservation* o = request.mutable_observation();
  o->set_frame(last_.frame + 1);
  o->mutable_values()->Add(frame.begin(), frame.end());
  absl::StatusOr<ControlStep> step = impl_->Exchange(request, "the observation");
  if (step.ok()) last_ = *step;
  return step;
}

absl::Status ControlSession::Finish() {
  if (impl_->ended) {
    return absl::FailedPreconditionError(
        absl::StrCat("finish: session ", impl_->session_id, " has ended"));
  }
  v1::ControlRequest request;
  request.mutable_finish();
  impl_->stream->Write(request);
  impl_->stream->WritesDone();
  v1::ControlResponse ignored;
  while (impl_->stream->Read(&ignored)) {
  }
  return impl_->Close();
}

void ControlSession::Cancel() {
  if (impl_->ended) return;
  impl_->context.TryCancel();
  impl_->Close().IgnoreError();  // CANCELLED; nothing to report
}

absl::StatusOr<std::unique_ptr<ControlSession>> Planner::StartControl(
    const ControlSettings& settings) {
  v1::ControlRequest request;
  internal::ToProto(settings, request.mutable_start());
  return internal::WithStreamRetry<std::unique_ptr<ControlSession>>(
      impl_->options, [&]() -> absl::StatusOr<std::unique_ptr<ControlSession>> {
        auto impl = std::make_unique<ControlSession::Impl>();
        impl->channel = impl_->channel;
        internal::PrepareContext(impl_->options, settings.deadline, &impl->context);
        impl->stream = impl_->stub->Control(&impl->context);
        std::unique_ptr<ControlSession> session(new ControlSession(std::move(impl)));
        GLEAN_ASSIGN_OR_RETURN(session->last_, session->impl_->Exchange(request, "the start"));
        return session;
      });
}

}  // namespace glean::client
