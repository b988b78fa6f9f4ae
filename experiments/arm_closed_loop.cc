#include "experiments/arm_closed_loop.h"

#include <algorithm>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "base/status_macros.h"
#include "client/control_session.h"
#include "client/episode_session.h"
#include "experiments/arm_closed_loop_plot.h"
#include "experiments/arm_plots.h"
#include "experiments/arm_scoring.h"
#include "sim/arm_frame.h"

namespace glean::experiments {
namespace {

// What the control loop saw, frame by frame.
struct LoopRecord {
  std::vector<double> observed;  // frames 0..T-1, row-major [T, 17]
  std::vector<double> step_s, round_trip_s;
  int deadline_misses = 0;
  int clamped_values = 0;
  std::vector<client::Trajectory> plans;  // the first plan, then every step's
};

// The commands of the step's first command row with the job's actuation noise, clamped into
// the joint limits.
absl::StatusOr<std::vector<double>> NextCommand(const client::SimulatorInfo& sim,
                                                const client::ControlStep& step,
                                                const PerturbSpec& perturb, const ArmJob& job,
                                                LoopRecord* record) {
  if (step.commands.steps < 1 || step.commands.dims() != sim::kFrameDims) {
    return absl::InternalError(absl::StrCat("control step ", step.frame, ": ", step.commands.steps,
                                            " command rows of ", step.commands.dims(),
                                            " dims; need one of ", sim::kFrameDims));
  }
  client::Trajectory row = step.commands;
  row.steps = 1;
  row.values.resize(row.dims());
  AddJointNoise(perturb, job.test, job.run, step.frame + 1, &row);
  record->clamped_values += ClampCommands(sim, &row);
  std::vector<double> command;
  for (int d : sim.command_dims) command.push_back(row.at(0, d));
  return command;
}

// An observed frame clamped into the model's codec range, as a controller must before it hands
// the frame to the planner (a block knocked off the table reads beyond the range); returns how
// many values moved.
int ClampObservation(const client::ModelInfo& m, std::vector<double>* frame) {
  int clamped = 0;
  for (size_t d = 0; d < frame->size() && d < m.dims.size(); ++d) {
    const double c = std::clamp((*frame)[d], m.dims[d].min, m.dims[d].max);
    if (c != (*frame)[d]) ++clamped, (*frame)[d] = c;
  }
  return clamped;
}

// t = 0..T-2: the last reply's next command goes to the episode, and the frame it yields to the
// session.
absl::Status DriveEpisode(const client::SimulatorInfo& sim, const client::ModelInfo& m,
                          const PerturbSpec& perturb, const ArmJob& job, int timesteps,
                          client::ControlSession* session, client::EpisodeSession* episode,
                          LoopRecord* record) {
  for (int t = 0; t + 1 < timesteps; ++t) {
    GLEAN_ASSIGN_OR_RETURN(const std::vector<double> command,
                           NextCommand(sim, session->last_step(), perturb, job, record));
    GLEAN_ASSIGN_OR_RETURN(const client::ObservedFrame frame, episode->Step(command));
    record->observed.insert(record->observed.end(), frame.values.begin(), frame.values.end());
    std::vector<double> observation = frame.values;
    record->clamped_values += ClampObservation(m, &observation);
    const absl::Time sent = absl::Now();
    GLEAN_ASSIGN_OR_RETURN(const client::ControlStep reply, session->Observe(observation));
    record->round_trip_s.push_back(absl::ToDoubleSeconds(absl::Now() - sent));
    record->step_s.push_back(reply.step_time_s);
    if (reply.deadline_missed) ++record->deadline_misses;
    record->plans.push_back(reply.plan);
  }
  return absl::OkStatus();
}

// The figures both modes share: the plan scored (frames 0..T-1), the executed frames scored, and
// the episode's outcome.
ArmRun MeasuredRun(const client::ModelInfo& m, const ArmTestCase& test, const ArmJob& job,
                   const char* mode, const client::ControlStep& plan_step,
                   const client::Trajectory& executed, const client::EpisodeReport& report) {
  ArmRun run;
  run.model = m.name, run.version = m.version, run.kind = m.kind;
  run.test = job.test, run.run = job.run, run.mode = mode;
  const TrajectoryScore planned = ScoreTrajectory(m, plan_step.plan, test.truth);
  run.rmse = planned.rmse, run.gd = planned.gd;
  const TrajectoryScore done = ScoreTrajectory(m, executed, test.truth);
  run.executed_rmse = done.rmse, run.executed_gd = done.gd;
  run.kld_pq_sum = plan_step.kld_pq_sum;
  run.kld_pq_mean = plan_step.kld_pq_sum / test.truth.rows();
  RecordEpisode(report, &run);
  return run;
}

client::Trajectory ObservedTrajectory(const client::SimulatorInfo& sim,
                                      std::vector<double> values) {
  client::Trajectory t;
  t.names = sim.dim_names;
  t.units = sim.dim_units;
  t.steps = static_cast<int>(values.size() / sim::kFrameDims);
  t.values = std::move(values);
  return t;
}

client::ControlSettings SessionSettings(const ArmExperiment& ex, const client::ModelInfo& m,
                                        const ArmTestCase& test, const ArmJob& job,
                                        const std::vector<double>& first_frame) {
  client::ControlSettings s;
  s.model = m.name;
  s.version = m.version;
  s.first_frame = first_frame;
  for (int g : m.goal_dims) s.goal.push_back(test.truth(test.truth.rows() - 1, g));
  // The first plan is the open run's: the same options, so the same plan.
  s.options = ArmPlanOptions(ex, job);
  s.step_iterations = ex.step_iterations;
  s.step_candidates = ex.step_candidates;
  s.window = ex.window;
  s.observed_weight = ex.observed_weight;
  s.goal_weight = ex.goal_weight;
  s.goal_weight_schedule = ex.goal_weight_schedule;
  s.command_smoothing = ex.command_smoothing;
  if (ex.decode_posterior_mean) s.decode_posterior_mean = true;
  s.commands_ahead = 1;
  // Every reply carries its plan: the first is the open run's, the last is the closed run's
  // scored plan, and the ones between are the replanned futures of the plot.
  s.include_plan = true;
  s.step_deadline = ex.step_deadline;
  return s;
}

// Frame 0 of a stepped episode in the test's scene, frame 0 commanded as the demonstration's.
// glean-sim paces a --real_time episode from its frame 0, and the arm should hold still while
// the first plan is made (seconds, as a robot would wait): so frame 0 is read from an episode
// opened only for it, and the episode the loop drives opens after the first plan. The
// simulation is deterministic; ClosedRun checks that both start from the same frame.
absl::StatusOr<std::vector<double>> FrameZero(const ArmDaemons& daemons, const ArmTestCase& test,
                                              const client::EpisodeSettings& settings) {
  GLEAN_ASSIGN_OR_RETURN(std::unique_ptr<client::EpisodeSession> probe,
                         daemons.sim->StartEpisode(test.scene, settings));
  std::vector<double> frame = probe->last_frame().values;
  probe->Cancel();
  return frame;
}

// The closed run: the session's first plan from frame 0, then the episode driven to the last
// frame by the session, and both finished. `first` receives the session's first step.
absl::StatusOr<ArmRun> ClosedRun(const ArmExperiment& ex, const ArmDaemons& daemons,
                                 const ArmTestCase& test, const ArmJob& job,
                                 client::ControlStep* first) {
  const client::ModelInfo& m = *job.model;
  const int timesteps = static_cast<int>(test.truth.rows());
  client::EpisodeSettings episode_settings;
  for (int d = 0; d < sim::kProprioDims; ++d) {
    episode_settings.first_command.push_back(test.truth(0, d));
  }
  episode_settings.frames = timesteps;
  episode_settings.perturbations = TaskBlockPerturbations(ex.perturb, test.scene, daemons.sim_info);
  GLEAN_ASSIGN_OR_RETURN(const std::vector<double> frame_zero,
                         FrameZero(daemons, test, episode_settings));
  GLEAN_ASSIGN_OR_RETURN(
      std::unique_ptr<client::ControlSession> session,
      daemons.planner->StartControl(SessionSettings(ex, m, test, job, frame_zero)));
  *first = session->last_step();
  if (first->plan.steps != timesteps) {
    return absl::InternalError(absl::StrCat("the first control step carries a plan of ",
                                            first->plan.steps, " frames; need ", timesteps));
  }
  GLEAN_ASSIGN_OR_RETURN(std::unique_ptr<client::EpisodeSession> episode,
                         daemons.sim->StartEpisode(test.scene, episode_settings));
  if (episode->last_frame().values != frame_zero) {
    return absl::InternalError(
        "glean-sim observed another frame 0 in the same scene with the same first command");
  }
  LoopRecord record;
  record.observed = frame_zero;
  record.plans.push_back(first->plan);
  GLEAN_RETURN_IF_ERROR(DriveEpisode(daemons.sim_info, m, ex.perturb, job, timesteps, session.get(),
                                     episode.get(), &record));
  GLEAN_ASSIGN_OR_RETURN(const client::EpisodeReport report, episode->Finish());
  const client::ControlStep last = session->last_step();
  GLEAN_RETURN_IF_ERROR(session->Finish());

  const client::Trajectory executed = ObservedTrajectory(daemons.sim_info, record.observed);
  ArmRun run = MeasuredRun(m, test, job, "closed", last, executed, report);
  run.plan_s = first->step_time_s;
  run.clamped_values = record.clamped_values;
  run.steps = static_cast<int>(record.step_s.size());
  run.step_s_median = Quantile(record.step_s, 0.5);
  run.step_s_p99 = Quantile(record.step_s, 0.99);
  run.round_trip_s_median = Quantile(record.round_trip_s, 0.5);
  run.round_trip_s_p99 = Quantile(record.round_trip_s, 0.99);
  run.deadline_misses = record.deadline_misses;
  if (job.run == 0 && job.test < kClosedLoopPlottedTests) {
    GLEAN_RETURN_IF_ERROR(SaveClosedLoopTrajectories(ex.out_dir, run, executed, record.plans));
  }
  return run;
}

// The open run: the session's first step is the offline plan (the same first frame, goal,
// options and seed that Plan takes), so it is executed blind here rather than planned again.
absl::StatusOr<ArmRun> OpenRun(const ArmExperiment& ex, const ArmDaemons& daemons,
                               const ArmTestCase& test, const ArmJob& job,
                               const client::ControlStep& first) {
  client::Trajectory commands = first.plan;
  AddJointNoise(ex.perturb, job.test, job.run, 0, &commands);
  const int clamped = ClampCommands(daemons.sim_info, &commands);
  GLEAN_ASSIGN_OR_RETURN(
      const client::EpisodeReport report,
      daemons.sim->ExecutePlan(test.scene, commands, /*record_frames=*/true,
                               TaskBlockPerturbations(ex.perturb, test.scene, daemons.sim_info)));
  ArmRun run = MeasuredRun(*job.model, test, job, "open", first, report.frames, report);
  run.plan_s = first.step_time_s;
  run.clamped_values = clamped;
  if (job.run == 0)
    GLEAN_RETURN_IF_ERROR(SaveRunTrajectories(ex.out_dir, run, first.plan, report.frames));
  return run;
}

}  // namespace

absl::StatusOr<std::vector<ArmRun>> RunClosedLoopJob(const ArmExperiment& ex,
                                                     const ArmDaemons& daemons,
                                                     const ArmTestCase& test, const ArmJob& job) {
  // The closed run goes first: a paced (--real_time) episode must not wait on the open one.
  client::ControlStep first;
  absl::StatusOr<ArmRun> closed = ClosedRun(ex, daemons, test, job, &first);
  if (!closed.ok()) return JobError(job, closed.status());
  absl::StatusOr<ArmRun> open = OpenRun(ex, daemons, test, job, first);
  if (!open.ok()) return JobError(job, open.status());
  return std::vector<ArmRun>{*std::move(open), *std::move(closed)};
}

}  // namespace glean::experiments
