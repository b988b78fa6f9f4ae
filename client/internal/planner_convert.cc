#include "client/internal/planner_convert.h"

namespace glean::client::internal {

void ToProto(const PlanOptions& o, glean::v1::PlanOptions* p) {
  p->set_iterations(o.iterations);
  p->set_rate(o.rate);
  p->set_candidates(o.candidates);
  p->set_seed(o.seed);
  p->set_progress_interval(o.progress_interval);
  p->set_include_best_plan(o.include_best_plan);
  p->set_return_all_candidates(o.return_all_candidates);
  p->set_hold_frames(o.hold_frames);
  p->mutable_hold_dims()->Add(o.hold_dims.begin(), o.hold_dims.end());
  if (o.warm_start.has_value()) p->set_warm_start(*o.warm_start);
  p->set_stop_window(o.stop_window);
  p->set_stop_tolerance(o.stop_tolerance);
}

void ToProto(const ControlSettings& s, glean::v1::ControlStart* p) {
  p->set_model(s.model);
  p->set_version(s.version);
  p->mutable_first_frame()->Add(s.first_frame.begin(), s.first_frame.end());
  p->mutable_goal()->Add(s.goal.begin(), s.goal.end());
  ToProto(s.options, p->mutable_options());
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
