#include "client/simulator_client.h"

#include <utility>

#include "base/status_macros.h"
#include "client/internal/grpc_call_util.h"
#include "glean/v1/simulator.grpc.pb.h"

namespace glean::client {
namespace {

namespace v1 = glean::v1;
using internal::FromProto;

void ToProto(const SimScene& s, v1::Scene* p) {
  for (const auto& [x, y] : s.blocks_cm) {
    v1::Point2* b = p->add_blocks();
    b->set_x_cm(x);
    b->set_y_cm(y);
  }
  for (const auto& [x, y] : s.discs_cm) {
    v1::Point2* d = p->add_discs();
    d->set_x_cm(x);
    d->set_y_cm(y);
  }
  if (s.task_block >= 0 || s.task_disc >= 0) {
    p->mutable_task()->set_block(s.task_block);
    p->mutable_task()->set_disc(s.task_disc);
  }
}

SimScene FromProto(const v1::Scene& p) {
  SimScene s;
  for (const v1::Point2& b : p.blocks()) s.blocks_cm.emplace_back(b.x_cm(), b.y_cm());
  for (const v1::Point2& d : p.discs()) s.discs_cm.emplace_back(d.x_cm(), d.y_cm());
  if (p.has_task()) {
    s.task_block = p.task().block();
    s.task_disc = p.task().disc();
  }
  return s;
}

EpisodeReport FromProto(const v1::EpisodeReport& p) {
  EpisodeReport r;
  r.success = p.success();
  r.placement_error_cm = p.placement_error_cm();
  for (const v1::BlockOutcome& b : p.blocks()) {
    r.blocks.push_back({b.x_cm(), b.y_cm(), b.z_cm(), b.tilt_deg(), b.nearest_disc(),
                        b.placement_error_cm(), b.on_disc()});
  }
  for (const v1::GraspEvent& g : p.grasps()) r.grasps.push_back({g.frame(), g.block()});
  for (const v1::Failure& f : p.failures()) {
    r.failures.push_back({f.kind(), f.frame(), f.block(), f.description()});
  }
  if (p.has_frames()) r.frames = FromProto(p.frames());
  r.simulated_time_s = p.simulated_time_s();
  r.wall_time_s = p.wall_time_s();
  return r;
}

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

struct Simulator::Impl : internal::Connection<v1::Simulator> {};

Simulator::Simulator(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Simulator::~Simulator() = default;

absl::StatusOr<std::unique_ptr<Simulator>> Simulator::Connect(const std::string& target,
                                                              const ConnectionOptions& options) {
  auto impl = std::make_unique<Impl>();
  RETURN_IF_ERROR(impl->Open(target, options, "sim"));
  return std::unique_ptr<Simulator>(new Simulator(std::move(impl)));
}

absl::StatusOr<SimulatorInfo> Simulator::Describe() {
  return impl_->Unary<v1::SimulatorDescription, SimulatorInfo>(
      [&](grpc::ClientContext* context, v1::SimulatorDescription* response) {
        return impl_->stub->Describe(context, v1::DescribeRequest(), response);
      },
      [](const v1::SimulatorDescription& d) { return FromProto(d); });
}

absl::StatusOr<EpisodeReport> Simulator::ExecutePlan(const SimScene& scene, const Trajectory& plan,
                                                     bool record_frames) {
  v1::ExecutePlanRequest request;
  ToProto(scene, request.mutable_scene());
  internal::ToProto(plan, request.mutable_plan());
  request.set_record_frames(record_frames);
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
  internal::SetDeadline(impl_->options, absl::ZeroDuration(), &context);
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
