#include "client/simulator_client.h"

#include <utility>

#include "base/status_macros.h"
#include "client/internal/grpc_call_util.h"
#include "client/internal/sim_convert.h"

namespace glean::client {
namespace {

namespace v1 = glean::v1;
using internal::FromProto;
using internal::ToProto;

SimulatorInfo FromProto(const v1::SimulatorDescription& d) {
  SimulatorInfo info;
  info.frames = d.frames();
  info.frame_duration_s = d.frame_duration_s();
  info.physics_dt_s = d.physics_dt_s();
  for (const v1::DimensionInfo& dim : d.dims()) {
    info.dim_names.push_back(dim.name());
    info.dim_units.push_back(dim.unit());
  }
  info.command_dims.assign(d.command_dims().begin(), d.command_dims().end());
  info.goal_dims.assign(d.goal_dims().begin(), d.goal_dims().end());
  for (const v1::JointInfo& j : d.joints()) {
    info.joints.push_back(
        {j.name(), j.min_deg(), j.max_deg(), j.max_speed_deg_s(), j.max_torque_nm()});
  }
  info.gripper_min = d.gripper_min();
  info.gripper_max = d.gripper_max();
  const v1::Geometry& g = d.geometry();
  info.table_x_min_cm = g.table_x_min_cm();
  info.table_x_max_cm = g.table_x_max_cm();
  info.table_y_min_cm = g.table_y_min_cm();
  info.table_y_max_cm = g.table_y_max_cm();
  info.table_top_z_cm = g.table_top_z_cm();
  info.block_size_cm = g.block_size_cm();
  info.disc_diameter_cm = g.disc_diameter_cm();
  info.home_frame.assign(d.home_frame().begin(), d.home_frame().end());
  return info;
}

}  // namespace

Simulator::Simulator(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Simulator::~Simulator() = default;

absl::StatusOr<std::unique_ptr<Simulator>> Simulator::Connect(const std::string& target,
                                                              const ConnectionOptions& options) {
  auto impl = std::make_unique<Impl>();
  GLEAN_RETURN_IF_ERROR(impl->Open(target, options, "sim"));
  return std::unique_ptr<Simulator>(new Simulator(std::move(impl)));
}

absl::StatusOr<SimulatorInfo> Simulator::Describe() {
  return impl_->Unary<v1::SimulatorDescription, SimulatorInfo>(
      [&](grpc::ClientContext* context, v1::SimulatorDescription* response) {
        return impl_->stub->Describe(context, v1::DescribeRequest(), response);
      },
      [](const v1::SimulatorDescription& d) { return FromProto(d); });
}

absl::StatusOr<EpisodeReport> Simulator::ExecutePlan(
    const SimScene& scene, const Trajectory& plan, bool record_frames,
    const std::vector<Perturbation>& perturbations) {
  v1::ExecutePlanRequest request;
  ToProto(scene, request.mutable_scene());
  internal::ToProto(plan, request.mutable_plan());
  request.set_record_frames(record_frames);
  for (const Perturbation& p : perturbations) ToProto(p, request.add_perturbations());
  return impl_->Unary<v1::EpisodeReport, EpisodeReport>(
      [&](grpc::ClientContext* context, v1::EpisodeReport* response) {
        return impl_->stub->ExecutePlan(context, request, response);
      },
      [](const v1::EpisodeReport& report) { return FromProto(report); });
}

absl::Status Simulator::GenerateDemonstrations(
    int count, uint64_t seed,
    const std::function<bool(const SimDemonstration&)>& on_demonstration) {
  v1::GenerateDemonstrationsRequest request;
  request.set_count(count);
  request.set_seed(seed);
  grpc::ClientContext context;
  internal::PrepareContext(impl_->options, absl::ZeroDuration(), &context);
  auto reader = impl_->stub->GenerateDemonstrations(&context, request);
  return internal::ReadStream<v1::DemonstrationEvent>(
      &context, reader.get(),
      [&](const v1::DemonstrationEvent& event) {
        if (!event.has_demonstration() || !on_demonstration) return true;
        const v1::Demonstration& d = event.demonstration();
        return on_demonstration({d.index(), FromProto(d.scene()), FromProto(d.trajectory()),
                                 d.grasp_frame(), d.last_moving_frame(), FromProto(d.report())});
      },
      "the callback stopped the demonstrations");
}

}  // namespace glean::client
