#include "sweep/sim_score.h"

#include "absl/strings/str_cat.h"
#include "base/status_macros.h"
#include "client/simulator_client.h"
#include "experiments/arm_cases.h"
#include "experiments/arm_scoring.h"
#include "sweep/validation_score.h"

namespace glean::sweep {
namespace {

client::Trajectory ToClient(const models::Model& model, const models::Trajectory& t) {
  client::Trajectory out;
  out.steps = static_cast<int>(t.rows());
  for (const models::DimCodec& d : model.spec.codec.dims()) {
    out.names.push_back(d.name);
    out.units.push_back(d.unit);
  }
  out.values.assign(t.data(), t.data() + t.size());
  return out;
}

}  // namespace

absl::StatusOr<glean::v1::SweepTrialResult> ScoreInSimulator(
    const models::Model& model, const std::vector<models::Trajectory>& validation,
    const std::string& scenes_path, const glean::v1::SweepScoring& scoring, int threads,
    const std::string& sim_address) {
  const std::string csv_path = scenes_path.substr(0, scenes_path.rfind("_scenes.csv")) + ".csv";
  GLEAN_ASSIGN_OR_RETURN(std::vector<experiments::ArmTestCase> cases,
                         experiments::LoadArmCases(csv_path, scenes_path));
  if (cases.size() != validation.size()) {
    return absl::FailedPreconditionError(absl::StrCat(scenes_path, ": ", cases.size(),
                                                      " scenes for ", validation.size(),
                                                      " validation sequences"));
  }
  GLEAN_ASSIGN_OR_RETURN(std::unique_ptr<client::Simulator> sim,
                         client::Simulator::Connect(sim_address));
  GLEAN_ASSIGN_OR_RETURN(client::SimulatorInfo info, sim->Describe());
  if (model.spec.codec.raw_dims() != 17 || model.spec.timesteps != info.frames) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--sim: the model has ", model.spec.codec.raw_dims(), " dims and ", model.spec.timesteps,
        " steps; glean-sim executes 17 dims and ", info.frames, " frames"));
  }
  int successes = 0;
  auto execute = [&](int sequence, const models::PlanResult& plan) -> absl::Status {
    client::Trajectory commands = ToClient(model, plan.plan);
    experiments::ClampCommands(info, &commands);
    GLEAN_ASSIGN_OR_RETURN(client::EpisodeReport report,
                           sim->ExecutePlan(cases[sequence].scene, commands));
    if (report.success) ++successes;
    return absl::OkStatus();
  };
  GLEAN_ASSIGN_OR_RETURN(glean::v1::SweepTrialResult result,
                         ScoreOnValidation(model, validation, scoring, threads, execute));
  result.set_successes(successes);
  result.set_episodes(result.plans());
  return result;
}

}  // namespace glean::sweep
