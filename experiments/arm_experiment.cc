#include "experiments/arm_experiment.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <thread>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/synchronization/mutex.h"
#include "base/atomic_file.h"
#include "base/progress_line.h"
#include "base/status_macros.h"
#include "client/planner_client.h"
#include "client/simulator_client.h"
#include "experiments/arm_cases.h"
#include "experiments/arm_closed_loop.h"
#include "experiments/arm_job.h"
#include "experiments/arm_plots.h"
#include "experiments/arm_report.h"
#include "experiments/arm_runs.h"
#include "experiments/arm_scoring.h"
#include "models/csv.h"
#include "sim/arm_frame.h"

namespace glean::experiments {
namespace {

using sim::kFrameDims;

// "a:1,b:2" as one gRPC target that round_robin spreads over: "ipv4:a:1,b:2" for IPv4
// addresses; a single address of any form is used as it is.
absl::StatusOr<std::string> PlannerTarget(const std::vector<std::string>& planners) {
  if (planners.empty()) return absl::InvalidArgumentError("planner: no address given");
  if (planners.size() == 1) return planners[0];
  for (const std::string& p : planners) {
    const std::string host = p.substr(0, p.rfind(':'));
    std::vector<absl::string_view> parts = absl::StrSplit(host, '.');
    bool ipv4 = parts.size() == 4 && p.find(':') != std::string::npos;
    for (absl::string_view part : parts) {
      int v;
      ipv4 = ipv4 && absl::SimpleAtoi(part, &v) && v >= 0 && v <= 255;
    }
    if (!ipv4) {
      return absl::InvalidArgumentError(absl::StrCat(
          "planner: '", p, "' is not an IPv4 host:port; several planners must be given so"));
    }
  }
  return absl::StrCat("ipv4:", absl::StrJoin(planners, ","));
}

// The plan settings the runs in an output directory were made with: --resume must not mix runs
// of different settings in one table.
absl::Status CheckPlanSettings(const ArmExperiment& ex) {
  const std::string path = absl::StrCat(ex.out_dir, "/plan_settings.txt");
  std::string settings =
      absl::StrCat("iterations\t", ex.iterations, "\nhold_frames\t", ex.hold_frames, "\n");
  // Open-loop runs without a perturbation keep the settings file they always had; so do
  // closed-loop runs that leave the goal weight, the smoothing and the decoding to the server.
  if (ex.closed_loop) {
    absl::StrAppend(&settings, "closed_loop\t1\nstep_iterations\t", ex.step_iterations,
                    "\nstep_candidates\t", ex.step_candidates, "\nwindow\t", ex.window,
                    "\nobserved_weight\t", ex.observed_weight, "\nstep_deadline_ms\t",
                    absl::ToInt64Milliseconds(ex.step_deadline), "\n");
    if (ex.goal_weight != 0 ||
        ex.goal_weight_schedule != client::GoalWeightSchedule::kServerDefault) {
      absl::StrAppend(&settings, "goal_weight\t", ex.goal_weight, "\ngoal_weight_schedule\t",
                      GoalWeightScheduleName(ex.goal_weight_schedule), "\n");
    }
    if (ex.command_smoothing != 0) {
      absl::StrAppend(&settings, "command_smoothing\t", ex.command_smoothing, "\n");
    }
    if (ex.decode_posterior_mean) absl::StrAppend(&settings, "decode_posterior_mean\t1\n");
  }
  // Runs that leave these at the defaults keep the settings file they always had.
  if (ex.candidates != 0) absl::StrAppend(&settings, "candidates\t", ex.candidates, "\n");
  if (ex.warm_start.has_value()) {
    absl::StrAppend(&settings, "warm_start\t", *ex.warm_start ? 1 : 0, "\n");
  }
  if (ex.stop_window != 0) {
    absl::StrAppend(&settings, "stop_window\t", ex.stop_window, "\nstop_tolerance\t",
                    ex.stop_tolerance, "\n");
  }
  if (ex.perturb.frame > 0) {
    absl::StrAppend(&settings, "perturb\t", ex.perturb.frame, ":", ex.perturb.cm, "\n");
  }
  if (ex.perturb.joint_noise_deg > 0) {
    absl::StrAppend(&settings, "joint_noise_deg\t", ex.perturb.joint_noise_deg, "\n");
  }
  if (ex.resume) {
    absl::StatusOr<std::string> kept = ReadFile(path);
    if (kept.ok() && *kept != settings) {
      return absl::FailedPreconditionError(absl::StrCat(
          "--resume: the runs in ", ex.out_dir, " were planned with\n", *kept,
          "and this run asks for\n", settings, "give another --out or the same settings"));
    }
  }
  return WriteFileAtomically(path, settings);
}

// The served models the experiment plans with: ex.models, or every 17-dim model; each must fit
// the simulator's frames.
absl::StatusOr<std::vector<client::ModelInfo>> SelectModels(
    const ArmExperiment& ex, const std::vector<client::ModelInfo>& served,
    const client::SimulatorInfo& sim_info, const std::string& target) {
  std::vector<client::ModelInfo> models;
  for (const client::ModelInfo& m : served) {
    const bool wanted = ex.models.empty() ? m.dims.size() == kFrameDims
                                          : std::find(ex.models.begin(), ex.models.end(), m.name) !=
                                                ex.models.end();
    if (wanted) models.push_back(m);
  }
  for (const std::string& name : ex.models) {
    if (std::none_of(models.begin(), models.end(),
                     [&](const client::ModelInfo& m) { return m.name == name; })) {
      return absl::NotFoundError(absl::StrCat("models: '", name, "' is not served by ", target));
    }
  }
  if (models.empty())
    return absl::NotFoundError(absl::StrCat("no 17-dim model is served by ", target));
  for (const client::ModelInfo& m : models) {
    if (m.dims.size() != kFrameDims || m.timesteps != sim_info.frames) {
      return absl::InvalidArgumentError(
          absl::StrCat("models: '", m.name, "' has ", m.dims.size(), " dims and ", m.timesteps,
                       " steps; the simulator needs 17 and ", sim_info.frames));
    }
  }
  return models;
}

// runs.tsv rewritten whole (atomically) with the runs that survive from an earlier run (with
// --resume), then opened for appending; `done` receives those runs. In a closed-loop experiment
// a job's open run whose closed run was not written (a crash between the two lines) is dropped,
// and the job runs again.
absl::StatusOr<std::FILE*> OpenRunLog(const ArmExperiment& ex, const std::string& runs_path,
                                      std::vector<ArmRun>* done) {
  if (ex.resume) {
    absl::StatusOr<std::string> text = ReadFile(runs_path);
    if (text.ok()) {
      GLEAN_ASSIGN_OR_RETURN(*done, ParseArmRuns(*text));
    }
  }
  if (ex.closed_loop) {
    std::set<std::string> closed;
    for (const ArmRun& r : *done) {
      if (r.mode == "closed") closed.insert(r.Key());
    }
    done->erase(std::remove_if(done->begin(), done->end(),
                               [&](const ArmRun& r) { return closed.count(r.Key()) == 0; }),
                done->end());
  }
  std::string log_text = ArmRunsHeader() + "\n";
  for (const ArmRun& r : *done) absl::StrAppend(&log_text, ArmRunToLine(r), "\n");
  GLEAN_RETURN_IF_ERROR(WriteFileAtomically(runs_path, log_text));
  std::FILE* log = std::fopen(runs_path.c_str(), "a");
  if (log == nullptr) return absl::InternalError(absl::StrCat("cannot append to ", runs_path));
  return log;
}

// Every (model, test, run) not yet in `done` (closed loop: without its closed run).
std::vector<ArmJob> JobsToDo(const std::vector<client::ModelInfo>& models, size_t tests, int runs,
                             bool closed_loop, const std::vector<ArmRun>& done) {
  std::set<std::string> done_keys;
  for (const ArmRun& r : done) {
    if (!closed_loop || r.mode == "closed") done_keys.insert(r.Key());
  }
  std::vector<ArmJob> jobs;
  for (const client::ModelInfo& m : models) {
    for (int t = 0; t < static_cast<int>(tests); ++t) {
      for (int r = 0; r < runs; ++r) {
        ArmRun key;
        key.model = m.name, key.version = m.version, key.test = t, key.run = r;
        if (done_keys.count(key.Key()) == 0) jobs.push_back({&m, t, r});
      }
    }
  }
  return jobs;
}

// One open-loop job: its plan from the planners, scored against the demonstration, then
// executed in the simulator; run 0 of each test keeps its trajectories. Errors name the model,
// test and run.
absl::StatusOr<std::vector<ArmRun>> RunOpenLoopJob(const ArmExperiment& ex,
                                                   const ArmDaemons& daemons,
                                                   const ArmTestCase& test, const ArmJob& job) {
  const client::ModelInfo& m = *job.model;
  client::PlanRequest request;
  request.model = m.name;
  request.version = m.version;
  for (int d = 0; d < kFrameDims; ++d) request.initial.push_back(test.truth(0, d));
  for (int g : m.goal_dims) request.goal.push_back(test.truth(test.truth.rows() - 1, g));
  request.options = ArmPlanOptions(ex, job);
  absl::StatusOr<client::PlanResult> plan = daemons.planner->Plan(request);
  if (!plan.ok()) return JobError(job, plan.status());
  ArmRun run;
  run.model = m.name, run.version = m.version, run.kind = m.kind;
  run.test = job.test, run.run = job.run;
  const TrajectoryScore planned = ScoreTrajectory(m, plan->plan, test.truth);
  run.rmse = planned.rmse, run.gd = planned.gd;
  run.kld_pq_sum = plan->kld_pq_sum;
  run.kld_pq_mean = plan->kld_pq_mean;
  run.plan_s = plan->wall_time_s;
  client::Trajectory commands = plan->plan;
  AddJointNoise(ex.perturb, job.test, job.run, 0, &commands);
  run.clamped_values = ClampCommands(daemons.sim_info, &commands);
  absl::StatusOr<client::EpisodeReport> episode =
      daemons.sim->ExecutePlan(test.scene, commands, /*record_frames=*/true,
                               TaskBlockPerturbations(ex.perturb, test.scene, daemons.sim_info));
  if (!episode.ok()) return JobError(job, episode.status());
  RecordEpisode(*episode, &run);
  const TrajectoryScore executed = ScoreTrajectory(m, episode->frames, test.truth);
  run.executed_rmse = executed.rmse, run.executed_gd = executed.gd;
  if (job.run == 0) {
    absl::Status saved = SaveRunTrajectories(ex.out_dir, run, plan->plan, episode->frames);
    if (!saved.ok()) return JobError(job, saved);
  }
  return std::vector<ArmRun>{run};
}

// Runs the jobs on ex.in_flight threads, open or closed loop, each job's runs appended to `log`
// (in one write) as it finishes and to `results`; the first error stops the rest, as does
// ex.stop_requested.
absl::Status RunJobs(const ArmExperiment& ex, const ArmDaemons& daemons,
                     const std::vector<ArmTestCase>& tests, const std::vector<ArmJob>& jobs,
                     std::FILE* log, std::vector<ArmRun>* results) {
  const auto run_job = ex.closed_loop ? RunClosedLoopJob : RunOpenLoopJob;
  absl::Mutex mu;
  absl::Status failure;
  std::atomic<size_t> next{0};
  ProgressLine progress(0, static_cast<int64_t>(jobs.size()), "runs");
  int finished = 0;
  auto worker = [&] {
    for (;;) {
      const size_t i = next.fetch_add(1);
      if (i >= jobs.size()) return;
      if (ex.stop_requested != nullptr && ex.stop_requested->load()) return;
      {
        absl::MutexLock lock(&mu);
        if (!failure.ok()) return;
      }
      const ArmJob& job = jobs[i];
      absl::StatusOr<std::vector<ArmRun>> runs = run_job(ex, daemons, tests[job.test], job);
      absl::MutexLock lock(&mu);
      if (!runs.ok()) {
        if (failure.ok()) failure = runs.status();
        return;
      }
      std::string lines, detail;
      for (const ArmRun& r : *runs) {
        absl::StrAppend(&lines, ArmRunToLine(r), "\n");
        absl::StrAppendFormat(&detail, ", %s %s %.2f cm", r.mode, r.success ? "success" : "failure",
                              r.placement_error_cm);
      }
      std::fputs(lines.c_str(), log);
      std::fflush(log);
      results->insert(results->end(), runs->begin(), runs->end());
      progress.Update(++finished, absl::StrFormat("%s test %d run %d%s", job.model->name, job.test,
                                                  job.run, detail));
    }
  };
  std::vector<std::thread> threads;
  threads.reserve(ex.in_flight);
  for (int i = 0; i < ex.in_flight; ++i) threads.emplace_back(worker);
  for (std::thread& t : threads) t.join();
  progress.Finish();
  return failure;
}

// The closed loop's and the perturbation's settings against each other and the simulator.
absl::Status CheckLoopSettings(const ArmExperiment& ex, const client::SimulatorInfo& sim) {
  if (ex.perturb.frame >= sim.frames) {
    return absl::InvalidArgumentError(absl::StrCat("perturb frame = ", ex.perturb.frame,
                                                   "; the episode has frames 0..", sim.frames - 1));
  }
  const std::pair<const char*, int> counts[] = {{"step_iterations", ex.step_iterations},
                                                {"step_candidates", ex.step_candidates},
                                                {"window", ex.window},
                                                {"command_smoothing", ex.command_smoothing}};
  for (const auto& [name, value] : counts) {
    if (value < 0) {
      return absl::InvalidArgumentError(absl::StrCat(name, " = ", value, "; need >= 0"));
    }
  }
  if (!std::isfinite(ex.observed_weight) || ex.observed_weight < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("observed_weight = ", ex.observed_weight, "; need >= 0 (0: the server's)"));
  }
  if (!std::isfinite(ex.goal_weight) || ex.goal_weight < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("goal_weight = ", ex.goal_weight, "; need >= 0 (0: the server's)"));
  }
  if (ex.step_deadline < absl::ZeroDuration()) {
    return absl::InvalidArgumentError(
        absl::StrCat("step_deadline = ", absl::FormatDuration(ex.step_deadline), "; need >= 0"));
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status JobError(const ArmJob& job, const absl::Status& status) {
  return absl::Status(status.code(), absl::StrCat(job.model->name, " test ", job.test, " run ",
                                                  job.run, ": ", status.message()));
}

std::vector<int> ArmHeldDims() {
  std::vector<int> dims;
  for (int b = 0; b < sim::kBlocks; ++b) {
    for (int j = 0; j < 3; ++j) dims.push_back(sim::BlockXyzDim(b) + j);
  }
  return dims;
}

client::PlanOptions ArmPlanOptions(const ArmExperiment& ex, const ArmJob& job) {
  client::PlanOptions o;
  o.iterations = ex.iterations;
  o.candidates = ex.candidates;
  o.seed = job.run;
  o.warm_start = ex.warm_start;
  o.stop_window = ex.stop_window;
  o.stop_tolerance = ex.stop_tolerance;
  o.hold_frames = ex.hold_frames;
  if (ex.hold_frames > 0) o.hold_dims = ArmHeldDims();
  return o;
}

absl::StatusOr<client::GoalWeightSchedule> ParseGoalWeightSchedule(absl::string_view name) {
  for (client::GoalWeightSchedule s :
       {client::GoalWeightSchedule::kServerDefault, client::GoalWeightSchedule::kConstant,
        client::GoalWeightSchedule::kPerObservedFrame}) {
    if (name == GoalWeightScheduleName(s)) return s;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("goal_weight_schedule = '", name,
                   "'; need constant or per_observed_frame (none: the server's)"));
}

const char* GoalWeightScheduleName(client::GoalWeightSchedule schedule) {
  switch (schedule) {
    case client::GoalWeightSchedule::kServerDefault:
      return "";
    case client::GoalWeightSchedule::kConstant:
      return "constant";
    case client::GoalWeightSchedule::kPerObservedFrame:
      return "per_observed_frame";
  }
  return "";
}

absl::Status RunArmExperiment(const ArmExperiment& ex) {
  if (ex.runs < 1)
    return absl::InvalidArgumentError(absl::StrCat("runs = ", ex.runs, "; need >= 1"));
  if (ex.in_flight < 1) {
    return absl::InvalidArgumentError(absl::StrCat("in_flight = ", ex.in_flight, "; need >= 1"));
  }
  GLEAN_ASSIGN_OR_RETURN(const std::string target, PlannerTarget(ex.planners));
  ArmDaemons daemons;
  client::ConnectionOptions connection = ex.connection;
  connection.retry_plan_streams = true;
  GLEAN_ASSIGN_OR_RETURN(daemons.planner, client::Planner::Connect(target, connection));
  GLEAN_ASSIGN_OR_RETURN(daemons.sim, client::Simulator::Connect(ex.sim, connection));
  GLEAN_ASSIGN_OR_RETURN(daemons.sim_info, daemons.sim->Describe());
  GLEAN_RETURN_IF_ERROR(CheckLoopSettings(ex, daemons.sim_info));
  GLEAN_ASSIGN_OR_RETURN(std::vector<client::ModelInfo> served, daemons.planner->ListModels());
  GLEAN_ASSIGN_OR_RETURN(const std::vector<client::ModelInfo> models,
                         SelectModels(ex, served, daemons.sim_info, target));
  GLEAN_ASSIGN_OR_RETURN(std::vector<ArmTestCase> tests,
                         LoadArmCases(ex.test_dir + "/test.csv", ex.test_dir + "/test_scenes.csv"));
  if (ex.max_tests > 0 && static_cast<int>(tests.size()) > ex.max_tests) tests.resize(ex.max_tests);

  GLEAN_RETURN_IF_ERROR(MakeDirectories(absl::StrCat(ex.out_dir, "/runs")));
  GLEAN_RETURN_IF_ERROR(CheckPlanSettings(ex));
  const std::string runs_path = absl::StrCat(ex.out_dir, "/runs.tsv");
  std::vector<ArmRun> done;
  GLEAN_ASSIGN_OR_RETURN(std::FILE * log, OpenRunLog(ex, runs_path, &done));
  const std::vector<ArmJob> jobs = JobsToDo(models, tests.size(), ex.runs, ex.closed_loop, done);
  std::fprintf(stderr, "arm experiment%s: %zu models x %zu tests x %d runs; %zu to do, %zu done\n",
               ex.closed_loop ? " (open and closed loop)" : "", models.size(), tests.size(),
               ex.runs, jobs.size(), done.size());
  std::vector<ArmRun> results = done;
  absl::Status failure = RunJobs(ex, daemons, tests, jobs, log, &results);
  std::fclose(log);
  if (!failure.ok()) return failure;
  if (ex.stop_requested != nullptr && ex.stop_requested->load()) {
    return absl::CancelledError(absl::StrCat("stopped; ", results.size(), " runs are in ",
                                             runs_path, ", --resume continues"));
  }
  std::vector<LookAheadRun> look_ahead;
  if (!ex.model_repository.empty()) {
    GLEAN_ASSIGN_OR_RETURN(look_ahead,
                           RunLookAhead(ex.model_repository, ComparisonSet(ex, models), tests,
                                        ex.look_ahead_iterations, ex.out_dir, ex.resume));
  }
  return WriteArmReport(ex, models, tests, daemons.sim_info, results, look_ahead);
}

}  // namespace glean::experiments
