// Fuzz target: the planner's request validation (server/planner_proto.h). The bytes are read as
// a PlanRequest and as a ControlRequest (a session's start or an observation), each checked
// against the three shipped model kinds: GLean's PV-RNN (2D), FM and SI (the arm). What passes is
// what the planner may run: frames of the model's size, finite, options inside the limits.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_check.h"
#include "fuzz/shipped_model.h"
#include "glean/v1/planner.pb.h"
#include "models/plan.h"
#include "server/planner_proto.h"

namespace {

// A plain array: a global pointer keeps each model reachable to the leak checker, where a
// vector's buffer would be freed by its destructor before the check.
const glean::models::Model* models_[3] = {};

bool Finite(const glean::models::VecX<double>& v) { return v.allFinite(); }

void CheckPlan(const glean::v1::PlanRequest& request, const glean::models::Model& model) {
  namespace m = glean::models;
  const m::PlanLimits limits;  // the daemon's defaults
  glean::server::PlanInputs in;
  if (!glean::server::ValidatePlanRequest(request, model, limits, &in).ok()) return;
  FUZZ_CHECK(in.initial.size() == model.spec.codec.raw_dims(), "initial has every dim");
  FUZZ_CHECK(Finite(in.initial) && Finite(in.goal), "the frames are finite");
  FUZZ_CHECK(
      m::CheckPlanOptions(in.options, limits, model.spec.timesteps, model.spec.codec.raw_dims())
          .ok(),
      "the options are inside the limits");
}

void CheckControl(const glean::v1::ControlRequest& request, const glean::models::Model& model) {
  namespace m = glean::models;
  const m::PlanLimits limits;
  if (request.has_start()) {
    glean::server::ControlInputs in;
    if (!glean::server::ValidateControlStart(request.start(), model, limits, &in).ok()) return;
    FUZZ_CHECK(in.first_frame.size() == model.spec.codec.raw_dims(), "frame 0 has every dim");
    FUZZ_CHECK(Finite(in.first_frame) && Finite(in.goal), "the frames are finite");
    FUZZ_CHECK(in.commands_ahead >= 1, "at least one command ahead");
    FUZZ_CHECK(m::CheckOnlinePlanOptions(in.options, limits, model.spec.timesteps,
                                         model.spec.codec.raw_dims())
                   .ok(),
               "the online options are inside the limits");
  }
  if (request.has_observation()) {
    m::VecX<double> frame;
    if (!glean::server::ValidateObservationValues(request.observation(), model, &frame).ok()) {
      return;
    }
    FUZZ_CHECK(frame.size() == model.spec.codec.raw_dims() && Finite(frame),
               "an observation is a whole, finite frame");
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  glean::fuzz::SilenceProtobufLogs();
  models_[0] = &glean::fuzz::ShippedModel("branching_strong");
  models_[1] = &glean::fuzz::ShippedModel("arm_fm");
  models_[2] = &glean::fuzz::ShippedModel("arm_si");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  glean::v1::PlanRequest plan;
  const bool is_plan = plan.ParseFromArray(data, static_cast<int>(size));
  glean::v1::ControlRequest control;
  const bool is_control = control.ParseFromArray(data, static_cast<int>(size));
  for (const glean::models::Model* model : models_) {
    if (is_plan) CheckPlan(plan, *model);
    if (is_control) CheckControl(control, *model);
  }
  return 0;
}
