// The server's reading of planner.proto in process: a ControlStart's options resolved against the
// model's plan defaults and the session's own, each step option checked in the wire's words, a
// plan request's frames and options, and an observation's values.
#include "server/planner_proto.h"

#include <cmath>
#include <limits>
#include <string>

#include "gtest/gtest.h"
#include "models/io/model_file.h"
#include "tests/testing/shipped_models.h"
#include "tests/testing/status_testing.h"

namespace glean::server {
namespace {

namespace v1 = glean::v1;
using ::glean::testing::HasError;
using ::glean::testing::kBranchingIntermediatePath;

class PlannerProtoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    absl::StatusOr<models::Model> model = models::ReadModelFile(kBranchingIntermediatePath);
    ASSERT_TRUE(model.ok()) << model.status();
    model_ = *std::move(model);
  }

  // A start in the model's range: frame 0 and a goal of the 2D task.
  static v1::ControlStart Start() {
    v1::ControlStart s;
    s.set_model("branching");
    s.add_first_frame(0.1);
    s.add_first_frame(0.2);
    s.add_goal(0.5);
    s.add_goal(0.6);
    return s;
  }

  // A plan request of the same frame 0 and goal.
  static v1::PlanRequest Request() {
    v1::PlanRequest r;
    r.set_model("branching");
    r.add_initial(0.1);
    r.add_initial(0.2);
    r.add_goal(0.5);
    r.add_goal(0.6);
    return r;
  }

  absl::Status Validate(const v1::ControlStart& start, ControlInputs* inputs = nullptr) const {
    ControlInputs scratch;
    return ValidateControlStart(start, model_, models::PlanLimits(), inputs ? inputs : &scratch);
  }

  models::Model model_;
};

TEST_F(PlannerProtoTest, AStartLeftAtZeroTakesTheModelsDefaults) {
  model_.plan_defaults.iterations = 321;
  model_.plan_defaults.candidates = 7;
  model_.plan_defaults.step_iterations = 45;
  ControlInputs inputs;
  ASSERT_TRUE(Validate(Start(), &inputs).ok());
  EXPECT_EQ(inputs.options.first.iterations, 321);
  EXPECT_EQ(inputs.options.first.candidates, 7);
  EXPECT_EQ(inputs.options.step_iterations, 45);
  const models::OnlinePlanOptions defaults;
  EXPECT_EQ(inputs.options.step_candidates, defaults.step_candidates);
  EXPECT_EQ(inputs.options.observed_weight, defaults.observed_weight);
  EXPECT_EQ(inputs.options.goal_weight, defaults.goal_weight);
  EXPECT_EQ(inputs.options.goal_weight_schedule, defaults.goal_weight_schedule);
  EXPECT_EQ(inputs.options.command_smoothing, defaults.command_smoothing);
  EXPECT_EQ(inputs.options.decode_posterior_mean, defaults.decode_posterior_mean);
  EXPECT_EQ(inputs.commands_ahead, 1);
  EXPECT_EQ(inputs.step_deadline, absl::ZeroDuration());
}

TEST_F(PlannerProtoTest, TheSessionsOwnStepOptionsWin) {
  model_.plan_defaults.step_iterations = 45;
  v1::ControlStart s = Start();
  s.set_step_iterations(9);
  s.set_step_candidates(2);
  s.mutable_options()->set_candidates(4);
  s.set_window(5);
  s.set_observed_weight(3);
  s.set_goal_weight(2);
  s.set_goal_weight_schedule(v1::GOAL_WEIGHT_SCHEDULE_CONSTANT);
  s.set_command_smoothing(3);
  s.set_decode_posterior_mean(true);
  s.set_commands_ahead(4);
  s.set_step_deadline_s(0.25);
  ControlInputs inputs;
  ASSERT_TRUE(Validate(s, &inputs).ok());
  EXPECT_EQ(inputs.options.step_iterations, 9);
  EXPECT_EQ(inputs.options.step_candidates, 2);
  EXPECT_EQ(inputs.options.window, 5);
  EXPECT_EQ(inputs.options.observed_weight, 3);
  EXPECT_EQ(inputs.options.goal_weight, 2);
  EXPECT_EQ(inputs.options.goal_weight_schedule, models::GoalWeightSchedule::kConstant);
  EXPECT_EQ(inputs.options.command_smoothing, 3);
  EXPECT_TRUE(inputs.options.decode_posterior_mean);
  EXPECT_EQ(inputs.commands_ahead, 4);
  EXPECT_EQ(inputs.step_deadline, absl::Milliseconds(250));
}

// A model carrying warm defaults starts its sessions warm with them unless the start says
// otherwise; a plan request left unset plans cold, with the cold defaults, as before the option.
TEST_F(PlannerProtoTest, AModelsWarmDefaultsStartItsSessionsWarmAndLeavePlansCold) {
  model_.plan_defaults.iterations = 321;
  model_.plan_defaults.candidates = 7;
  ControlInputs inputs;
  ASSERT_TRUE(Validate(Start(), &inputs).ok());
  EXPECT_FALSE(inputs.options.first.warm_start) << "no warm defaults: cold, as before";
  model_.plan_defaults.warm_candidates = 3;
  model_.plan_defaults.warm_iterations = 40;
  ASSERT_TRUE(Validate(Start(), &inputs).ok());
  EXPECT_TRUE(inputs.options.first.warm_start);
  EXPECT_EQ(inputs.options.first.candidates, 3);
  EXPECT_EQ(inputs.options.first.iterations, 40);
  v1::ControlStart set = Start();
  set.mutable_options()->set_iterations(55);
  ASSERT_TRUE(Validate(set, &inputs).ok());
  EXPECT_EQ(inputs.options.first.iterations, 55) << "the start's own value wins";
  EXPECT_EQ(inputs.options.first.candidates, 3);
  v1::ControlStart cold = Start();
  cold.mutable_options()->set_warm_start(false);
  ASSERT_TRUE(Validate(cold, &inputs).ok());
  EXPECT_FALSE(inputs.options.first.warm_start);
  EXPECT_EQ(inputs.options.first.candidates, 7);
  EXPECT_EQ(inputs.options.first.iterations, 321);

  v1::PlanRequest r = Request();
  PlanInputs plan;
  ASSERT_TRUE(ValidatePlanRequest(r, model_, models::PlanLimits(), &plan).ok());
  EXPECT_FALSE(plan.options.warm_start);
  EXPECT_EQ(plan.options.iterations, 321);
  r.mutable_options()->set_warm_start(true);
  ASSERT_TRUE(ValidatePlanRequest(r, model_, models::PlanLimits(), &plan).ok());
  EXPECT_TRUE(plan.options.warm_start);
  EXPECT_EQ(plan.options.candidates, 3);
  EXPECT_EQ(plan.options.iterations, 40);

  // An FM model holds no plan variables: its sessions stay cold whatever it carries.
  model_.kind = models::ModelKind::kFm;
  EXPECT_FALSE(models::WarmStartsByDefault(model_));
}

TEST_F(PlannerProtoTest, EveryBadStartFieldIsNamedWithItsValueAndRange) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    void (*edit)(v1::ControlStart*);
    std::string words;
  };
  const Case cases[] = {
      {[](v1::ControlStart* s) { s->set_step_iterations(-1); }, "start.step_iterations = -1"},
      {[](v1::ControlStart* s) { s->set_step_candidates(5000); }, "start.step_candidates = 5000"},
      {[](v1::ControlStart* s) { s->set_window(31); }, "start.window = 31"},
      {[](v1::ControlStart* s) { s->set_observed_weight(-2); }, "start.observed_weight = -2"},
      {[](v1::ControlStart* s) { s->set_goal_weight(2000); }, "start.goal_weight = 2000"},
      {[](v1::ControlStart* s) {
         s->set_goal_weight_schedule(static_cast<v1::GoalWeightSchedule>(9));
       },
       "start.goal_weight_schedule = 9; need 0..2"},
      {[](v1::ControlStart* s) { s->set_command_smoothing(11); }, "start.command_smoothing = 11"},
      {[](v1::ControlStart* s) { s->set_commands_ahead(30); },
       "start.commands_ahead = 30; need 0..29"},
      {[](v1::ControlStart* s) { s->set_step_deadline_s(-1); }, "start.step_deadline_s = -1"},
      {[](v1::ControlStart* s) { s->mutable_options()->set_iterations(30000); },
       "start.options.iterations = 30000; need 1..20000"},
      {[](v1::ControlStart* s) { s->mutable_options()->set_return_all_candidates(true); },
       "start.options.return_all_candidates = true"},
      {[](v1::ControlStart* s) { s->clear_first_frame(); }, "start.first_frame"},
      {[](v1::ControlStart* s) { s->add_goal(0.3); }, "start.goal"},
  };
  for (const Case& c : cases) {
    v1::ControlStart s = Start();
    c.edit(&s);
    EXPECT_TRUE(HasError(Validate(s), absl::StatusCode::kInvalidArgument, {c.words})) << c.words;
  }
  v1::ControlStart s = Start();
  s.set_first_frame(1, nan);
  EXPECT_TRUE(
      HasError(Validate(s), absl::StatusCode::kInvalidArgument, {"start.first_frame", "nan"}));
  s = Start();
  s.set_step_deadline_s(std::numeric_limits<double>::infinity());
  EXPECT_TRUE(
      HasError(Validate(s), absl::StatusCode::kInvalidArgument, {"start.step_deadline_s = inf"}));
}

TEST_F(PlannerProtoTest, APlanRequestTakesTheModelsDefaultsAndNamesABadField) {
  v1::PlanRequest r = Request();
  PlanInputs inputs;
  ASSERT_TRUE(ValidatePlanRequest(r, model_, models::PlanLimits(), &inputs).ok());
  EXPECT_EQ(inputs.options.iterations, model_.plan_defaults.iterations);
  EXPECT_EQ(inputs.options.candidates, model_.plan_defaults.candidates);
  EXPECT_EQ(inputs.initial.size(), 2);
  EXPECT_DOUBLE_EQ(inputs.goal[1], 0.6);
  models::PlanLimits tight;
  tight.max_candidates = 4;
  r.mutable_options()->set_candidates(5);
  EXPECT_TRUE(HasError(ValidatePlanRequest(r, model_, tight, &inputs),
                       absl::StatusCode::kInvalidArgument, {"options.candidates = 5; need 1..4"}));
  r.mutable_options()->set_candidates(0);
  r.add_goal(0.7);
  EXPECT_TRUE(HasError(ValidatePlanRequest(r, model_, models::PlanLimits(), &inputs),
                       absl::StatusCode::kInvalidArgument, {"goal"}));
}

TEST_F(PlannerProtoTest, AnObservationNeedsEveryDimFinite) {
  v1::ControlObservation o;
  o.set_frame(1);
  o.add_values(0.3);
  models::VecX<double> frame;
  EXPECT_TRUE(HasError(ValidateObservationValues(o, model_, &frame),
                       absl::StatusCode::kInvalidArgument, {"observation.values"}));
  o.add_values(std::nan(""));
  EXPECT_TRUE(HasError(ValidateObservationValues(o, model_, &frame),
                       absl::StatusCode::kInvalidArgument,
                       {"observation.values[1] (y) = nan is not finite"}));
  o.set_values(1, 0.4);
  ASSERT_TRUE(ValidateObservationValues(o, model_, &frame).ok());
  EXPECT_DOUBLE_EQ(frame[1], 0.4);
}

}  // namespace
}  // namespace glean::server
