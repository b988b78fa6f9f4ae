#include "sim/service/simulator_proto.h"

#include <cmath>
#include <string>
#include <utility>

#include "absl/strings/str_cat.h"
#include "base/status_macros.h"

namespace glean::sim {

absl::StatusOr<ContactRule> ContactRuleFromProto(int rule, ContactRule default_rule,
                                                 absl::string_view field) {
  switch (rule) {
    case glean::v1::CONTACT_RULE_UNSPECIFIED:
      return default_rule;
    case glean::v1::CONTACT_RULE_SLIDE:
      return ContactRule::kSlide;
    case glean::v1::CONTACT_RULE_STALL:
      return ContactRule::kStall;
    default:
      return absl::InvalidArgumentError(
          absl::StrCat(field, " = ", rule, "; need CONTACT_RULE_SLIDE or CONTACT_RULE_STALL"));
  }
}

absl::StatusOr<Scene> SceneFromProto(const glean::v1::Scene& p) {
  if (p.blocks_size() != kBlocks) {
    return absl::InvalidArgumentError(
        absl::StrCat("scene.blocks: ", p.blocks_size(), " given, need ", kBlocks));
  }
  if (p.discs_size() != kDiscs) {
    return absl::InvalidArgumentError(
        absl::StrCat("scene.discs: ", p.discs_size(), " given, need ", kDiscs));
  }
  Scene s;
  for (int b = 0; b < kBlocks; ++b) s.block_xy_cm[b] = {p.blocks(b).x_cm(), p.blocks(b).y_cm()};
  for (int d = 0; d < kDiscs; ++d) s.disc_xy_cm[d] = {p.discs(d).x_cm(), p.discs(d).y_cm()};
  if (p.has_task()) s.task = Task{p.task().block(), p.task().disc()};
  if (absl::Status valid = ValidateScene(s); !valid.ok()) return valid;
  return s;
}

void SceneToProto(const Scene& s, glean::v1::Scene* p) {
  for (int b = 0; b < kBlocks; ++b) {
    glean::v1::Point2* point = p->add_blocks();
    point->set_x_cm(s.block_xy_cm[b].x());
    point->set_y_cm(s.block_xy_cm[b].y());
  }
  for (int d = 0; d < kDiscs; ++d) {
    glean::v1::Point2* point = p->add_discs();
    point->set_x_cm(s.disc_xy_cm[d].x());
    point->set_y_cm(s.disc_xy_cm[d].y());
  }
  if (s.task.given()) {
    p->mutable_task()->set_block(s.task.block);
    p->mutable_task()->set_disc(s.task.disc);
  }
}

absl::StatusOr<FrameMatrix> PlanFromProto(const ArmModel& arm, const glean::v1::Trajectory& p,
                                          const EpisodeOptions& options) {
  if (p.steps() != options.frames) {
    return absl::InvalidArgumentError(
        absl::StrCat("plan.steps = ", p.steps(), "; need ", options.frames));
  }
  if (p.names_size() != 0 && p.names_size() != kFrameDims) {
    return absl::InvalidArgumentError(
        absl::StrCat("plan.names: ", p.names_size(), " dims named; need ", kFrameDims));
  }
  const int64_t expected = static_cast<int64_t>(options.frames) * kFrameDims;
  if (p.values_size() != expected) {
    return absl::InvalidArgumentError(absl::StrCat("plan.values: ", p.values_size(),
                                                   " values; need ", options.frames, " x ",
                                                   kFrameDims, " = ", expected));
  }
  FrameMatrix plan(options.frames, kFrameDims);
  for (int k = 0; k < options.frames; ++k) {
    for (int d = 0; d < kFrameDims; ++d) plan(k, d) = p.values(k * kFrameDims + d);
  }
  if (absl::Status valid = ValidatePlan(arm, plan, options); !valid.ok()) return valid;
  return plan;
}

std::vector<Perturbation> PerturbationsFromProto(
    const google::protobuf::RepeatedPtrField<glean::v1::Perturbation>& proto) {
  std::vector<Perturbation> out;
  for (const glean::v1::Perturbation& p : proto) {
    out.push_back(Perturbation{p.frame(), p.block(), p.dx_cm(), p.dy_cm()});
  }
  return out;
}

absl::StatusOr<Proprioception> CommandFromProto(
    const ArmModel& arm, const google::protobuf::RepeatedField<double>& proto,
    const std::string& field) {
  const Eigen::Map<const Eigen::VectorXd> values(proto.data(), proto.size());
  if (absl::Status valid = ValidateCommand(arm, values, field); !valid.ok()) return valid;
  return Proprioception(values);
}

absl::StatusOr<EpisodeOptions> EpisodeStartFromProto(const ArmModel& arm,
                                                     const glean::v1::EpisodeStart& p,
                                                     const EpisodeOptions& defaults,
                                                     Proprioception* first_command) {
  EpisodeOptions o = defaults;
  if (p.frames() != 0) o.frames = p.frames();
  if (p.frame_duration_s() != 0) o.frame_duration_s = p.frame_duration_s();
  o.record_frames = p.record_frames();
  GLEAN_ASSIGN_OR_RETURN(
      o.contact_rule,
      ContactRuleFromProto(p.contact_rule(), defaults.contact_rule, "start.contact_rule"));
  o.perturbations = PerturbationsFromProto(p.perturbations());
  if (absl::Status valid = ValidateEpisodeOptions(o); !valid.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("start.", valid.message()));
  }
  if (p.first_command_size() == 0) {
    *first_command = SteppedEpisode::HomeCommand(arm);
  } else {
    absl::StatusOr<Proprioception> c =
        CommandFromProto(arm, p.first_command(), "start.first_command");
    if (!c.ok()) return c.status();
    *first_command = *c;
  }
  return o;
}

absl::StatusOr<ExecuteInputs> ValidateExecutePlanRequest(const ArmModel& arm,
                                                         const glean::v1::ExecutePlanRequest& p,
                                                         const EpisodeOptions& defaults) {
  ExecuteInputs in;
  in.options = defaults;
  if (p.frame_duration_s() != 0) in.options.frame_duration_s = p.frame_duration_s();
  in.options.record_frames = p.record_frames();
  GLEAN_ASSIGN_OR_RETURN(
      in.options.contact_rule,
      ContactRuleFromProto(p.contact_rule(), defaults.contact_rule, "contact_rule"));
  if (absl::Status valid = ValidateEpisodeOptions(in.options); !valid.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("frame_duration_s: ", valid.message()));
  }
  in.options.perturbations = PerturbationsFromProto(p.perturbations());
  if (absl::Status valid = ValidateEpisodeOptions(in.options); !valid.ok()) return valid;
  absl::StatusOr<Scene> scene = SceneFromProto(p.scene());
  if (!scene.ok()) return scene.status();
  in.scene = *std::move(scene);
  absl::StatusOr<FrameMatrix> plan = PlanFromProto(arm, p.plan(), in.options);
  if (!plan.ok()) return plan.status();
  in.plan = *std::move(plan);
  return in;
}

void ObservedFrameToProto(int frame, const Frame& values, double simulated_time_s,
                          glean::v1::ObservedFrame* p) {
  p->set_frame(frame);
  for (int d = 0; d < kFrameDims; ++d) p->add_values(values(d));
  p->set_simulated_time_s(simulated_time_s);
}

void FramesToProto(const FrameMatrix& frames, glean::v1::Trajectory* p) {
  p->set_steps(static_cast<int>(frames.rows()));
  for (int d = 0; d < kFrameDims; ++d) {
    p->add_names(kDimNames[d]);
    p->add_units(kDimUnits[d]);
  }
  for (int k = 0; k < frames.rows(); ++k) {
    for (int d = 0; d < frames.cols(); ++d) p->add_values(frames(k, d));
  }
}

void ReportToProto(const EpisodeReport& r, glean::v1::EpisodeReport* p) {
  p->set_success(r.success);
  p->set_placement_error_cm(r.placement_error_cm);
  for (const BlockOutcome& b : r.blocks) {
    glean::v1::BlockOutcome* o = p->add_blocks();
    o->set_x_cm(b.position_cm.x());
    o->set_y_cm(b.position_cm.y());
    o->set_z_cm(b.position_cm.z());
    o->set_tilt_deg(b.tilt_deg);
    o->set_yaw_deg(b.yaw_deg);
    o->set_nearest_disc(b.nearest_disc);
    o->set_placement_error_cm(b.placement_error_cm);
    o->set_on_disc(b.on_disc);
    o->set_upright_on_table(b.upright_on_table);
  }
  for (const GraspRecord& g : r.grasps) {
    glean::v1::GraspEvent* e = p->add_grasps();
    e->set_frame(g.frame);
    e->set_block(g.block);
    e->set_offset_x_cm(g.offset_cm.x());
    e->set_offset_y_cm(g.offset_cm.y());
    e->set_offset_z_cm(g.offset_cm.z());
  }
  for (const ReleaseRecord& rel : r.releases) {
    glean::v1::ReleaseEvent* e = p->add_releases();
    e->set_frame(rel.frame);
    e->set_block(rel.block);
    e->set_height_above_table_cm(rel.height_above_table_cm);
  }
  for (const Failure& f : r.failures) {
    glean::v1::Failure* e = p->add_failures();
    e->set_kind(FailureName(f.kind));
    e->set_frame(f.frame);
    e->set_block(f.block);
    e->set_description(f.description);
  }
  for (const PerturbationRecord& rec : r.perturbations) {
    glean::v1::PerturbationOutcome* o = p->add_perturbations();
    o->mutable_perturbation()->set_frame(rec.frame);
    o->mutable_perturbation()->set_block(rec.block);
    o->mutable_perturbation()->set_dx_cm(rec.dx_cm);
    o->mutable_perturbation()->set_dy_cm(rec.dy_cm);
    o->set_applied(rec.applied);
    o->set_not_applied_because(rec.not_applied_because);
  }
  if (r.frames.rows() > 0) FramesToProto(r.frames, p->mutable_frames());
  p->set_simulated_time_s(r.simulated_time_s);
  p->set_physics_steps(r.physics_steps);
}

void DescribeToProto(const ArmModel& arm, const EpisodeOptions& options,
                     glean::v1::SimulatorDescription* p) {
  p->set_frames(options.frames);
  p->set_frame_duration_s(options.frame_duration_s);
  p->set_physics_dt_s(options.physics_dt_s);
  for (int d = 0; d < kFrameDims; ++d) {
    glean::v1::DimensionInfo* dim = p->add_dims();
    dim->set_name(kDimNames[d]);
    dim->set_unit(kDimUnits[d]);
  }
  for (int d = 0; d < kProprioDims; ++d) p->add_command_dims(d);
  for (int d = kProprioDims; d < kFrameDims; ++d) p->add_goal_dims(d);
  for (int j = 0; j < kJoints; ++j) {
    const JointSpec& spec = arm.joint(j);
    glean::v1::JointInfo* info = p->add_joints();
    info->set_name(spec.name);
    info->set_min_deg(spec.min_deg);
    info->set_max_deg(spec.max_deg);
    info->set_max_speed_deg_s(spec.max_speed_deg_s);
    info->set_max_torque_nm(spec.max_torque_nm);
  }
  // The home frame with the blocks at their nominal places.
  const JointVector& home_deg = arm.home_deg();
  const Eigen::Vector3d gripper_cm = arm.GripperPose(DegToRad(home_deg)).position_m * 100;
  const Eigen::Vector2d centre = WorkspaceCentreCm(arm);
  const double block_z_cm = Table().top_z_cm + kBlockSizeCm / 2;
  for (int j = 0; j < kJoints; ++j) p->add_home_frame(home_deg[j]);
  p->add_home_frame(100);
  for (int i = 0; i < 3; ++i) p->add_home_frame(gripper_cm[i]);
  for (double dx : {kBlockOffsetCm, -kBlockOffsetCm}) {
    p->add_home_frame(centre.x() + dx);
    p->add_home_frame(centre.y());
    p->add_home_frame(block_z_cm);
  }
  p->set_gripper_min(0);
  p->set_gripper_max(100);
  const TableSpec& t = Table();
  glean::v1::Geometry* g = p->mutable_geometry();
  g->set_table_x_min_cm(t.x_min_cm);
  g->set_table_x_max_cm(t.x_max_cm);
  g->set_table_y_min_cm(t.y_min_cm);
  g->set_table_y_max_cm(t.y_max_cm);
  g->set_table_top_z_cm(t.top_z_cm);
  g->set_block_size_cm(kBlockSizeCm);
  g->set_block_mass_kg(kBlockMassKg);
  g->set_disc_diameter_cm(kDiscDiameterCm);
  g->set_upper_arm_cm(arm.upper_arm_m() * 100);
  g->set_forearm_cm(arm.forearm_m() * 100);
  g->set_hand_cm(arm.hand_m() * 100);
  g->set_gripper_open_width_cm(arm.gripper().open_width_m * 100);
}

void DemonstrationToProto(int index, const Scene& scene, const Demonstration& demo,
                          glean::v1::Demonstration* p) {
  p->set_index(index);
  SceneToProto(scene, p->mutable_scene());
  FramesToProto(demo.frames, p->mutable_trajectory());
  p->set_grasp_frame(demo.grasp_frame);
  p->set_last_moving_frame(demo.last_moving_frame);
  ReportToProto(demo.report, p->mutable_report());
}

}  // namespace glean::sim
