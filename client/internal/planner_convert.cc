#include "client/internal/planner_convert.h"

namespace glean::client::internal {

void ToProto(const ControlSettings& s, glean::v1::ControlStart* p) {
  p->set_model(s.model);
  p->set_version(s.version);
  p->mutable_first_frame()->Add(s.first_frame.begin(), s.first_frame.end());
  p->mutable_goal()->Add(s.goal.begin(), s.goal.end());
  p->set_iterations(s.iterations);
  p->set_candidates(s.candidates);
  p->set_rate(s.rate);
  p->set_seed(s.seed);
  p->set_step_iterations(s.step_iterations);
  p->set_step_candidates(s.step_candidates);
  p->set_window(s.window);
  p->set_observed_weight(s.observed_weight);
  p->set_goal_weight(s.goal_weight);
  switch (s.goal_weight_schedule) {
    case GoalWeightSchedule::kServerDefault:
      p->set_goal_weight_schedule(glean::v1::GOAL_WEIGHT_SCHEDULE_UNSPECIFIED);
      break;
    case GoalWeightSchedule::kConstant:
      p->set_goal_weight_schedule(glean::v1::GOAL_WEIGHT_SCHEDULE_CONSTANT);
      break;
    case GoalWeightSchedule::kPerObservedFrame:
      p->set_goal_weight_schedule(glean::v1::GOAL_WEIGHT_SCHEDULE_PER_OBSERVED_FRAME);
      break;
  }
  p->set_command_smoothing(s.command_smoothing);
  if (s.decode_posterior_mean.has_value()) p->set_decode_posterior_mean(*s.decode_posterior_mean);
  p->set_hold_frames(s.hold_frames);
  p->mutable_hold_dims()->Add(s.hold_dims.begin(), s.hold_dims.end());
  p->set_commands_ahead(s.commands_ahead);
  p->set_include_plan(s.include_plan);
  p->set_step_deadline_s(absl::ToDoubleSeconds(s.step_deadline));
}

ControlStep FromProto(const glean::v1::ControlStep& p) {
  ControlStep s;
  s.frame = p.frame();
  s.commands = FromProto(p.commands());
  if (p.has_plan()) s.plan = FromProto(p.plan());
  s.iterations = p.iterations();
  s.loss = p.loss();
  s.reconstruction = p.reconstruction();
  s.goal_deviation = p.goal_deviation();
  s.kld_pq_sum = p.kld_pq_sum();
  s.observed_rmse = p.observed_rmse();
  s.step_time_s = p.step_time_s();
  s.deadline_missed = p.deadline_missed();
  return s;
}

}  // namespace glean::client::internal
