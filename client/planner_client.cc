#include "client/planner_client.h"

#include <optional>
#include <utility>

#include "base/status_macros.h"
#include "client/internal/grpc_call_util.h"
#include "client/internal/planner_convert.h"
#include "glean/v1/planner.grpc.pb.h"
#include "google/protobuf/io/tokenizer.h"
#include "google/protobuf/text_format.h"
#include "grpcpp/client_context.h"

namespace glean::client {
namespace {

namespace v1 = glean::v1;

using internal::FromProto;

std::string KindName(v1::ModelKind kind) {
  switch (kind) {
    case v1::MODEL_KIND_GLEAN:
      return "glean";
    case v1::MODEL_KIND_FM:
      return "fm";
    case v1::MODEL_KIND_SI:
      return "si";
    default:
      return "unknown";
  }
}

// Parse errors of a model's training config are not the caller's concern here.
class SilentErrors : public google::protobuf::io::ErrorCollector {
 public:
  void AddError(int, int, const std::string&) override {}
};

ModelInfo FromProto(const v1::ModelInfo& p) {
  ModelInfo m;
  m.name = p.name();
  m.version = p.version();
  m.versions.assign(p.versions().begin(), p.versions().end());
  m.kind = KindName(p.kind());
  m.timesteps = p.architecture().timesteps();
  for (const v1::LayerConfig& l : p.architecture().layers()) {
    m.layer_neurons.push_back(l.neurons());
    m.meta_prior.push_back(l.meta_prior());
  }
  // The training config travels as text in the provenance; a model trained before the field
  // existed, or one whose text does not parse, was trained with the default weight.
  v1::TrainConfig config;
  google::protobuf::TextFormat::Parser parser;
  SilentErrors silent;
  parser.RecordErrorsTo(&silent);
  parser.AllowUnknownField(true);
  if (parser.ParseFromString(p.provenance().config_text(), &config) &&
      config.has_initial_frame_weight()) {
    m.initial_frame_weight = config.initial_frame_weight();
  }
  for (const v1::DimensionCodec& d : p.architecture().dims()) {
    m.dims.push_back({d.name(), d.unit(), d.min(), d.max()});
  }
  m.goal_dims.assign(p.goal_dims().begin(), p.goal_dims().end());
  m.default_iterations = p.plan_defaults().iterations();
  m.default_rate = p.plan_defaults().rate();
  m.default_candidates = p.plan_defaults().candidates();
  m.default_step_iterations = p.plan_defaults().step_iterations();
  m.default_warm_candidates = p.plan_defaults().warm_candidates();
  m.default_warm_iterations = p.plan_defaults().warm_iterations();
  m.trained_epochs = p.provenance().epochs();
  m.trained_seed = p.provenance().seed();
  m.dataset_digest = p.provenance().dataset_digest();
  return m;
}

v1::PlanRequest ToProto(const PlanRequest& r) {
  v1::PlanRequest p;
  p.set_model(r.model);
  p.set_version(r.version);
  for (double v : r.initial) p.add_initial(v);
  for (double v : r.goal) p.add_goal(v);
  internal::ToProto(r.options, p.mutable_options());
  return p;
}

PlanResult FromProto(const v1::PlanResult& p) {
  PlanResult r;
  r.plan_id = p.plan_id();
  r.plan = FromProto(p.plan());
  r.loss = p.loss();
  r.reconstruction = p.reconstruction();
  r.complexity.assign(p.complexity().begin(), p.complexity().end());
  r.kld_pq_sum = p.kld_pq_sum();
  r.kld_pq_mean = p.kld_pq_mean();
  r.goal_deviation = p.goal_deviation();
  r.iterations = p.iterations();
  r.converged = p.stop_reason() == v1::STOP_REASON_CONVERGED;
  r.wall_time_s = p.wall_time_s();
  r.queue_time_s = p.queue_time_s();
  r.model = p.model();
  r.version = p.version();
  r.seed = p.seed();
  r.best_candidate = p.best_candidate();
  for (const v1::PlanCandidate& c : p.candidates()) {
    r.candidate_loss.push_back(c.loss());
    if (c.has_plan()) r.candidates.push_back(FromProto(c.plan()));
  }
  return r;
}

}  // namespace

Planner::Planner(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Planner::~Planner() = default;

absl::StatusOr<std::unique_ptr<Planner>> Planner::Connect(const std::string& target,
                                                          const ConnectionOptions& options) {
  auto impl = std::make_unique<Impl>();
  GLEAN_RETURN_IF_ERROR(impl->Open(target, options, "server"));
  return std::unique_ptr<Planner>(new Planner(std::move(impl)));
}

absl::StatusOr<std::vector<ModelInfo>> Planner::ListModels() {
  return impl_->Unary<v1::ListModelsResponse, std::vector<ModelInfo>>(
      [&](grpc::ClientContext* context, v1::ListModelsResponse* response) {
        return impl_->stub->ListModels(context, v1::ListModelsRequest(), response);
      },
      [](const v1::ListModelsResponse& response) {
        std::vector<ModelInfo> models;
        for (const v1::ModelInfo& m : response.models()) models.push_back(FromProto(m));
        return models;
      });
}

absl::StatusOr<ModelInfo> Planner::GetModel(const std::string& name, int64_t version) {
  v1::GetModelRequest request;
  request.set_name(name);
  request.set_version(version);
  return impl_->Unary<v1::ModelInfo, ModelInfo>(
      [&](grpc::ClientContext* context, v1::ModelInfo* response) {
        return impl_->stub->GetModel(context, request, response);
      },
      [](const v1::ModelInfo& response) { return FromProto(response); });
}

absl::StatusOr<PlanResult> Planner::Plan(const PlanRequest& request,
                                         const ProgressCallback& progress,
                                         const AcceptedCallback& accepted) {
  const v1::PlanRequest proto = ToProto(request);
  return internal::WithStreamRetry<PlanResult>(impl_->options, [&]() -> absl::StatusOr<PlanResult> {
    grpc::ClientContext context;
    internal::PrepareContext(impl_->options, request.deadline, &context);
    std::unique_ptr<grpc::ClientReader<v1::PlanEvent>> reader = impl_->stub->Plan(&context, proto);
    std::optional<PlanResult> result;
    const absl::Status status = internal::ReadStream<v1::PlanEvent>(
        &context, reader.get(),
        [&](const v1::PlanEvent& event) {
          if (event.has_accepted() && accepted) {
            const v1::PlanAccepted& a = event.accepted();
            accepted({a.plan_id(), a.queue_position(), a.model(), a.version()});
          } else if (event.has_progress() && progress) {
            const v1::PlanProgress& p = event.progress();
            return progress({p.iteration(), p.best_loss(), p.mean_loss(), p.goal_deviation(),
                             p.kld(), FromProto(p.best_plan())});
          } else if (event.has_result()) {
            result = FromProto(event.result());
          }
          return true;
        },
        "the progress callback stopped the plan");
    if (!status.ok()) return status;
    if (!result.has_value()) return absl::InternalError("the plan stream ended without a result");
    return *std::move(result);
  });
}

absl::Status Planner::CancelPlan(const std::string& plan_id) {
  v1::CancelPlanRequest request;
  request.set_plan_id(plan_id);
  return impl_
      ->Unary<v1::CancelPlanResponse, bool>(
          [&](grpc::ClientContext* context, v1::CancelPlanResponse* response) {
            return impl_->stub->CancelPlan(context, request, response);
          },
          [](const v1::CancelPlanResponse&) { return true; })
      .status();
}

std::string SerializePlanOptions(const PlanOptions& options) {
  v1::PlanOptions proto;
  internal::ToProto(options, &proto);
  return proto.SerializeAsString();
}

}  // namespace glean::client
