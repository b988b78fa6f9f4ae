#include "client/internal/sim_convert.h"

#include "client/internal/grpc_call_util.h"

namespace glean::client::internal {

namespace v1 = glean::v1;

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
  for (const v1::GraspEvent& g : p.grasps()) {
    r.grasps.push_back({g.frame(), g.block(), g.offset_x_cm(), g.offset_y_cm(), g.offset_z_cm()});
  }
  for (const v1::Failure& f : p.failures()) {
    r.failures.push_back({f.kind(), f.frame(), f.block(), f.description()});
  }
  for (const v1::PerturbationOutcome& o : p.perturbations()) {
    const v1::Perturbation& q = o.perturbation();
    r.perturbations.push_back(
        {{q.frame(), q.block(), q.dx_cm(), q.dy_cm()}, o.applied(), o.not_applied_because()});
  }
  r.late_steps = p.late_steps();
  if (p.has_frames()) r.frames = FromProto(p.frames());
  r.simulated_time_s = p.simulated_time_s();
  r.wall_time_s = p.wall_time_s();
  return r;
}

void ToProto(const Perturbation& p, v1::Perturbation* proto) {
  proto->set_frame(p.frame);
  proto->set_block(p.block);
  proto->set_dx_cm(p.dx_cm);
  proto->set_dy_cm(p.dy_cm);
}

}  // namespace glean::client::internal
