#include "experiments/arm_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "base/atomic_file.h"
#include "base/format_number.h"
#include "base/status_macros.h"
#include "experiments/arm_closed_loop_plot.h"
#include "experiments/arm_closed_loop_table.h"
#include "experiments/arm_plots.h"
#include "experiments/branching_results.h"
#include "experiments/paper_values.h"
#include "experiments/report_json.h"
#include "glean/v1/report.pb.h"
#include "models/look_ahead.h"
#include "sim/arm_frame.h"

namespace glean::experiments {
namespace {

// Per model: each measure per run (averaged over the tests), and the pooled simulator outcomes.
struct ModelSummary {
  const client::ModelInfo* info = nullptr;
  int runs = 0, episodes = 0, successes = 0, clamped_episodes = 0;
  std::vector<double> rmse, gd, kld_sum, kld_mean;  // per run
  std::vector<double> success_rate;                 // per run, %
  std::vector<double> error_success_cm;             // per run, mean over its successes
  double plan_s = 0;                                // mean
  std::map<std::string, int> failures;              // kind -> episodes
};

ModelSummary Summarise(const client::ModelInfo& m, const std::vector<ArmRun>& runs) {
  ModelSummary s;
  s.info = &m;
  std::map<int, std::vector<const ArmRun*>> by_run;
  for (const ArmRun& r : runs) {
    // The paper's tables hold the open runs; closed runs have a table of their own.
    if (r.model == m.name && r.version == m.version && r.mode == "open") {
      by_run[r.run].push_back(&r);
    }
  }
  double plan_s = 0;
  for (const auto& [run, rs] : by_run) {
    double rmse = 0, gd = 0, ks = 0, km = 0, err = 0;
    int ok = 0;
    for (const ArmRun* r : rs) {
      rmse += r->rmse, gd += r->gd, ks += r->kld_pq_sum, km += r->kld_pq_mean;
      plan_s += r->plan_s;
      ++s.episodes;
      if (r->clamped_values > 0) ++s.clamped_episodes;
      if (r->success) ++ok, err += r->placement_error_cm;
      for (absl::string_view kind : absl::StrSplit(r->failures, ',', absl::SkipEmpty())) {
        ++s.failures[std::string(kind)];
      }
    }
    const double n = rs.size();
    s.rmse.push_back(rmse / n), s.gd.push_back(gd / n);
    s.kld_sum.push_back(ks / n), s.kld_mean.push_back(km / n);
    s.success_rate.push_back(100.0 * ok / n);
    if (ok > 0) s.error_success_cm.push_back(err / ok);
    s.successes += ok;
  }
  s.runs = static_cast<int>(by_run.size());
  s.plan_s = s.episodes > 0 ? plan_s / s.episodes : 0;
  return s;
}

std::string PlusMinus(const std::vector<double>& v, const char* format) {
  if (v.empty()) return "--";
  const MeanSd s = Stats(v);
  return absl::StrCat(FormatNumber(format, s.mean), " +- ", FormatNumber(format, s.sd));
}

std::string Percent(const ModelSummary& s) {
  return s.episodes == 0 ? "--" : absl::StrFormat("%.1f %%", 100.0 * s.successes / s.episodes);
}

// Where a plan misses: the task block where the plan has it at the first frame and at the frame
// its gripper closes, and its gripper there, each against the true block (which does not move
// before the grasp). xy distances, cm; closing_frame -1 for a plan that never closes.
struct PlanMiss {
  int closing_frame = -1;
  double block_initial_cm = 0, block_closing_cm = 0, gripper_cm = 0;
};

PlanMiss MissOf(const models::Trajectory& plan, const ArmTestCase& test) {
  PlanMiss m;
  const int b = test.scene.task_block;
  if (b < 0 || plan.rows() < 2) return m;
  for (int k = 1; k < plan.rows() && m.closing_frame < 0; ++k) {
    if (plan(k, sim::kGripperDim) < 0.5 * plan(0, sim::kGripperDim)) m.closing_frame = k;
  }
  if (m.closing_frame < 0) return m;
  const int x = sim::BlockXyzDim(b), k = m.closing_frame;
  const double bx = test.truth(0, x), by = test.truth(0, x + 1);
  m.block_initial_cm = std::hypot(plan(0, x) - bx, plan(0, x + 1) - by);
  m.block_closing_cm = std::hypot(plan(k, x) - bx, plan(k, x + 1) - by);
  m.gripper_cm =
      std::hypot(plan(k, sim::kGripperXyzDim) - bx, plan(k, sim::kGripperXyzDim + 1) - by);
  return m;
}

// For each test, the xy distance of its task block from that block's mean position over the
// tests: how far off a plan would be that ignored the first frame's scene.
std::vector<double> SceneMeanMiss(const std::vector<ArmTestCase>& tests) {
  double sum[sim::kBlocks][2] = {{0, 0}, {0, 0}};
  for (const ArmTestCase& t : tests) {
    for (int b = 0; b < sim::kBlocks; ++b) {
      sum[b][0] += t.truth(0, sim::BlockXyzDim(b));
      sum[b][1] += t.truth(0, sim::BlockXyzDim(b) + 1);
    }
  }
  std::vector<double> miss;
  for (const ArmTestCase& t : tests) {
    const int b = t.scene.task_block;
    if (b < 0 || b >= sim::kBlocks) continue;
    const int x = sim::BlockXyzDim(b);
    miss.push_back(std::hypot(t.truth(0, x) - sum[b][0] / tests.size(),
                              t.truth(0, x + 1) - sum[b][1] / tests.size()));
  }
  return miss;
}

// The paper's meta-prior setting of a served model, from its own meta-priors and training.
MetaPriorSetting SettingOf(const client::ModelInfo& m) {
  return ArmSetting(m.meta_prior, m.initial_frame_weight);
}

// Tables and plots list GLean by meta-prior (weak, intermediate, strong, others), then SI, FM;
// models of one rank keep the order they are served in.
std::vector<client::ModelInfo> TableOrder(const std::vector<client::ModelInfo>& models) {
  auto rank = [](const client::ModelInfo& m) {
    if (m.kind != "glean") return m.kind == "si" ? 4 : 5;
    return static_cast<int>(SettingOf(m));
  };
  std::vector<client::ModelInfo> ordered = models;
  std::stable_sort(
      ordered.begin(), ordered.end(),
      [&](const client::ModelInfo& a, const client::ModelInfo& b) { return rank(a) < rank(b); });
  return ordered;
}

// tables.md and tables.csv as they grow.
struct Tables {
  std::string md;
  std::string csv =
      "table,model,version,kind,runs,episodes,kld_pq_sum,kld_pq_mean,rmse,rmse_sd,gd,gd_sd,"
      "success_pct,error_cm,error_cm_sd\n";

  void PlanRow(const ModelSummary& s, const std::string& paper) {
    absl::StrAppend(&md, "| ", s.info->name, " | ", s.runs, " | ",
                    absl::StrFormat("%.2f / %.4f", Stats(s.kld_sum).mean, Stats(s.kld_mean).mean),
                    " | ", PlusMinus(s.rmse, "%.4f"), " | ", PlusMinus(s.gd, "%.2e"), " | ", paper,
                    " |\n");
  }
  void SimRow(const ModelSummary& s, const std::string& paper) {
    absl::StrAppend(&md, "| ", s.info->name, " | ", s.episodes, " | ", Percent(s), " | ",
                    PlusMinus(s.error_success_cm, "%.2f"), " | ", s.clamped_episodes, " | ", paper,
                    " |\n");
  }
  void CsvRow(const char* table, const ModelSummary& s) {
    const MeanSd r = Stats(s.rmse), g = Stats(s.gd), e = Stats(s.error_success_cm);
    absl::StrAppendFormat(&csv, "%s,%s,%d,%s,%d,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.4g,%.6g,%.6g\n",
                          table, s.info->name, s.info->version, s.info->kind, s.runs, s.episodes,
                          Stats(s.kld_sum).mean, Stats(s.kld_mean).mean, r.mean, r.sd, g.mean, g.sd,
                          s.episodes ? 100.0 * s.successes / s.episodes : 0.0, e.mean, e.sd);
  }
};

constexpr char kPlanHeader[] =
    "| model | runs | KLD_pq sum / per step | RMSE +- sd | GD +- sd | paper: KLD_pq | RMSE | GD "
    "|\n|---|---|---|---|---|---|---|---|\n";
constexpr char kSimHeader[] =
    "| model | episodes | success | error at goal (cm, successes) +- sd | plans clamped | paper: "
    "success | error (cm) |\n|---|---|---|---|---|---|---|\n";

// exp2 and exp2sim: the GLean models by meta-prior; exp2cmp and exp2cmpsim: the comparison set.
void AddPlanTables(const std::vector<ModelSummary>& summaries,
                   const std::vector<const ModelSummary*>& comparison, Tables* t) {
  absl::StrAppend(&t->md, "## exp2: GLean plans by meta-prior, against the ground truth\n\n",
                  kPlanHeader);
  for (const ModelSummary& s : summaries) {
    if (s.info->kind != "glean") continue;
    t->PlanRow(s, PlanCells(PaperArmPlan(SettingOf(*s.info))));
    t->CsvRow("exp2", s);
  }
  absl::StrAppend(&t->md, "\n## exp2sim: GLean plans executed in glean-sim\n\n", kSimHeader);
  for (const ModelSummary& s : summaries) {
    if (s.info->kind != "glean") continue;
    t->SimRow(s, SimCells(PaperArmSim(SettingOf(*s.info))));
    t->CsvRow("exp2sim", s);
  }
  if (comparison.size() <= 1) return;
  absl::StrAppend(&t->md, "\n## exp2cmp: GLean against FM and SI, plans\n\n", kPlanHeader);
  for (const ModelSummary* s : comparison) {
    t->PlanRow(*s, PlanCells(PaperComparisonPlan(s->info->kind)));
    t->CsvRow("exp2cmp", *s);
  }
  absl::StrAppend(&t->md, "\n## exp2cmpsim: GLean against FM and SI, executed\n\n", kSimHeader);
  for (const ModelSummary* s : comparison) {
    t->SimRow(*s, SimCells(PaperComparisonSim(s->info->kind)));
    t->CsvRow("exp2cmpsim", *s);
  }
}

// exp2compare: the one-step look-ahead, per model of the comparison set over the tests; each row
// also goes into `results`.
void AddLookAheadTable(const ArmExperiment& ex, const std::vector<client::ModelInfo>& comparison,
                       const std::vector<LookAheadRun>& look_ahead, Tables* t,
                       v1::ArmResults* results) {
  if (look_ahead.empty()) return;
  absl::StrAppend(&t->md,
                  "\n## exp2compare: one-step look-ahead prediction, given the demonstration "
                  "so far\n\n| model | tests | RMSE +- sd over tests | s per sequence | paper: "
                  "RMSE |\n|---|---|---|---|---|\n");
  for (const client::ModelInfo& m : comparison) {
    std::vector<double> rmse;
    double seconds = 0;
    for (const LookAheadRun& r : look_ahead) {
      if (r.model == m.name && r.version == m.version) {
        rmse.push_back(r.rmse);
        seconds += r.seconds;
      }
    }
    if (rmse.empty()) continue;
    const MeanSd s = Stats(rmse);
    absl::StrAppend(&t->md, "| ", m.name, " | ", rmse.size(), " | ", PlusMinus(rmse, "%.4f"),
                    absl::StrFormat(" | %.2f | ", seconds / rmse.size()),
                    LookAheadCell(PaperLookAheadRmse(m.kind)), " |\n");
    absl::StrAppendFormat(&t->csv, "exp2compare,%s,%d,%s,,%d,,,%.6g,%.6g,,,,,\n", m.name, m.version,
                          m.kind, rmse.size(), s.mean, s.sd);
    v1::ArmResults::LookAhead* row = results->add_look_ahead();
    row->set_name(m.name);
    row->set_version(static_cast<int32_t>(m.version));
    row->set_kind(m.kind);
    row->set_tests(static_cast<int32_t>(rmse.size()));
    row->set_rmse(s.mean);
    row->set_rmse_sd(s.sd);
    row->set_seconds_per_sequence(seconds / rmse.size());
  }
  absl::StrAppend(
      &t->md,
      "\nThe prediction of frame k reads frames 0..k-1 only. FM and SI take the true frames as "
      "their inputs as in training (the sensory channels blended with their own output, 0.9 / "
      "0.1); GLean infers A over the frames so far by error regression (warm-started, ",
      ex.look_ahead_iterations > 0 ? ex.look_ahead_iterations
                                   : models::LookAheadOptions().iterations,
      " Adam iterations per step) and predicts with the prior's mean; SI infers its initial "
      "latent the same way. RMSE over the sensory dims 8-16 of frames 1-79, rescaled to [0, 1] "
      "by the codec range.\n");
}

// Where the plans miss, from the kept plans (run 0 of each test); "" without kept plans.
std::string MissTable(const ArmExperiment& ex, const std::vector<ModelSummary>& summaries,
                      const std::vector<ArmTestCase>& tests, const std::vector<ArmRun>& runs) {
  std::string rows;
  for (const ModelSummary& s : summaries) {
    std::vector<double> initial, closing, gripper;
    int plans = 0, successes = 0;
    for (size_t t = 0; t < tests.size(); ++t) {
      const std::optional<models::Trajectory> plan =
          ReadRunTrajectory(ex.out_dir, s.info->name, s.info->version, t, "plan");
      if (!plan.has_value()) continue;
      ++plans;
      for (const ArmRun& r : runs) {
        if (r.model == s.info->name && r.version == s.info->version &&
            r.test == static_cast<int>(t) && r.run == 0 && r.mode == "open" && r.success) {
          ++successes;  // the kept plans are the open runs'
        }
      }
      const PlanMiss m = MissOf(*plan, tests[t]);
      if (m.closing_frame < 0) continue;
      initial.push_back(m.block_initial_cm);
      closing.push_back(m.block_closing_cm);
      gripper.push_back(m.gripper_cm);
    }
    if (plans == 0) continue;
    absl::StrAppend(&rows, "| ", s.info->name, " | ", plans, " | ", successes, " | ",
                    initial.size(), " | ", PlusMinus(initial, "%.2f"), " | ",
                    PlusMinus(closing, "%.2f"), " | ", PlusMinus(gripper, "%.2f"), " |\n");
  }
  if (rows.empty()) return "";
  return absl::StrCat(
      "\n## Where the plans miss (run 0 of each test)\n\n| model | plans | successes | plans "
      "that close the gripper | task block in the plan at frame 0 (cm) | at the closing "
      "frame | planned gripper at the closing frame |\n|---|---|---|---|---|---|---|\n",
      rows,
      "\nxy distance (mean +- sd over plans) from the true task block, which stays where it "
      "is until it is grasped; the closing frame is the first whose gripper command is below "
      "half the initial one. About 2 cm across the fingers is what a grasp tolerates in "
      "glean-sim. A plan that ignored the first frame and put the task block at its mean "
      "position over these tests would be ",
      PlusMinus(SceneMeanMiss(tests), "%.2f"), " cm off.\n");
}

// The failures per model and what the measures mean.
std::string Notes(const ArmExperiment& ex, const std::vector<ModelSummary>& summaries,
                  size_t tests) {
  std::string md = "\nFailures named by the simulator (episodes):\n\n";
  for (const ModelSummary& s : summaries) {
    std::vector<std::string> parts;
    for (const auto& [kind, n] : s.failures) parts.push_back(absl::StrCat(kind, " ", n));
    absl::StrAppend(&md, "* ", s.info->name, ": ",
                    parts.empty() ? "none" : absl::StrJoin(parts, ", "),
                    absl::StrFormat(" (mean planning time %.2f s)\n", s.plan_s));
  }
  absl::StrAppend(&md,
                  "\nRMSE and GD compare the sensory dims 8-16, rescaled to [0, 1] by the "
                  "codec range, with the demonstration; GD is the squared error at the last "
                  "step. +- is the sd over runs (seeds) of the mean over the ",
                  tests,
                  " test sequences. The error at goal counts successful episodes "
                  "only, as the paper's does.\n");
  if (ex.hold_frames > 0) {
    absl::StrAppend(&md, "\nBeyond the paper, every plan here also scores the blocks' xyz (dims ",
                    absl::StrJoin(ArmHeldDims(), ", "),
                    ") at their values in the initial frame over frames 1..", ex.hold_frames,
                    " (`--hold_frames ", ex.hold_frames,
                    "`): the blocks stay where they are until the arm reaches them.\n");
  }
  if (ex.perturb.frame > 0) {
    absl::StrAppendFormat(
        &md,
        "\nPerturbed (`--perturb %d:%g`): the task block is moved %g cm just before frame %d "
        "is observed in every episode (open and closed loop), along y away from the other block "
        "(the "
        "other way where that would leave the table); the simulator applies it only to a block "
        "not yet grasped.\n",
        ex.perturb.frame, ex.perturb.cm, ex.perturb.cm, ex.perturb.frame);
  }
  if (ex.perturb.joint_noise_deg > 0) {
    absl::StrAppendFormat(&md,
                          "\nActuation noise (`--perturb joints:%g`): every joint command the arm "
                          "executes, from frame 1 on, gets Gaussian noise of %g deg sd, drawn per "
                          "joint and frame from the test and run (the same in the open and the "
                          "closed run).\n",
                          ex.perturb.joint_noise_deg, ex.perturb.joint_noise_deg);
  }
  return md;
}

// tables.csv widened by the closed-loop columns (blank in the other rows), then the closed-loop
// rows; unchanged without them.
std::string WithClosedLoopRows(const std::string& csv, const std::vector<LoopSummary>& loops) {
  if (loops.empty()) return csv;
  std::string out;
  bool header = true;
  for (absl::string_view line : absl::StrSplit(csv, '\n', absl::SkipEmpty())) {
    absl::StrAppend(&out, line, header ? "," + ClosedLoopCsvColumns() : ClosedLoopCsvBlanks(),
                    "\n");
    header = false;
  }
  for (const LoopSummary& s : loops) absl::StrAppend(&out, ClosedLoopCsvRow(s));
  return out;
}

// results.json's closed-loop rows and settings.
void AddClosedLoopResults(const ArmExperiment& ex, const std::vector<LoopSummary>& loops,
                          v1::ArmResults* out) {
  out->set_closed_loop(ex.closed_loop);
  out->set_step_iterations(ex.step_iterations);
  out->set_step_candidates(ex.step_candidates);
  out->set_window(ex.window);
  out->set_observed_weight(ex.observed_weight);
  out->set_goal_weight(ex.goal_weight);
  out->set_goal_weight_schedule(GoalWeightScheduleName(ex.goal_weight_schedule));
  out->set_command_smoothing(ex.command_smoothing);
  out->set_decode_posterior_mean(ex.decode_posterior_mean);
  out->set_step_deadline_s(absl::ToDoubleSeconds(ex.step_deadline));
  out->set_perturb_frame(ex.perturb.frame);
  out->set_perturb_cm(ex.perturb.cm);
  for (const LoopSummary& s : loops) {
    v1::ArmResults::ClosedLoop* row = out->add_closed_loop_rows();
    row->set_name(s.info->name);
    row->set_version(static_cast<int32_t>(s.info->version));
    row->set_kind(s.info->kind);
    row->set_mode(s.mode);
    row->set_runs(s.runs);
    row->set_episodes(s.episodes);
    row->set_successes(s.successes);
    row->set_error_cm(s.error_cm);
    row->set_error_cm_sem(s.error_cm_sem);
    row->set_rmse(s.rmse);
    row->set_gd(s.gd);
    row->set_executed_rmse(s.executed_rmse);
    row->set_executed_gd(s.executed_gd);
    row->set_step_s_median(s.step_s_median);
    row->set_step_s_p99(s.step_s_p99);
    row->set_round_trip_s_median(s.round_trip_s_median);
    row->set_round_trip_s_p99(s.round_trip_s_p99);
    row->set_steps(s.steps);
    row->set_deadline_misses(s.deadline_misses);
    row->set_late_frames(s.late_frames);
    row->set_clamped_values(s.clamped_values);
    row->set_perturbations_applied(s.perturbations_applied);
    row->set_perturbations_not_applied(s.perturbations_not_applied);
  }
}

// results.json without the look-ahead rows: the set-up and every summary figure.
v1::ArmResults ResultsMessage(const ArmExperiment& ex, size_t tests,
                              const std::vector<ModelSummary>& summaries) {
  v1::ArmResults out;
  out.set_tests(static_cast<int32_t>(tests));
  out.set_runs(ex.runs);
  out.set_iterations(ex.iterations);
  out.set_hold_frames(ex.hold_frames);
  if (ex.hold_frames > 0) {
    for (int d : ArmHeldDims()) out.add_hold_dims(d);
  }
  for (const ModelSummary& s : summaries) {
    const MeanSd r = Stats(s.rmse), g = Stats(s.gd), e = Stats(s.error_success_cm);
    v1::ArmResults::Model* m = out.add_models();
    m->set_name(s.info->name);
    m->set_version(static_cast<int32_t>(s.info->version));
    m->set_kind(s.info->kind);
    m->set_trained_epochs(static_cast<int32_t>(s.info->trained_epochs));
    m->set_trained_seed(s.info->trained_seed);
    m->set_dataset_digest(s.info->dataset_digest);
    m->set_runs(s.runs);
    m->set_episodes(s.episodes);
    m->set_kld_pq_sum(Stats(s.kld_sum).mean);
    m->set_kld_pq_mean(Stats(s.kld_mean).mean);
    m->set_rmse(r.mean);
    m->set_rmse_sd(r.sd);
    m->set_gd(g.mean);
    m->set_gd_sd(g.sd);
    m->set_successes(s.successes);
    m->set_error_cm(e.mean);
    m->set_error_cm_sd(e.sd);
    m->set_clamped_episodes(s.clamped_episodes);
    m->set_plan_s(s.plan_s);
  }
  return out;
}

}  // namespace

std::vector<client::ModelInfo> ComparisonSet(const ArmExperiment& ex,
                                             const std::vector<client::ModelInfo>& models) {
  std::string glean = ex.compare_glean;
  if (glean.empty()) {
    for (const client::ModelInfo& m : models) {
      if (m.kind == "glean" && SettingOf(m) == MetaPriorSetting::kIntermediate) glean = m.name;
    }
  }
  std::vector<client::ModelInfo> set;
  for (const client::ModelInfo& m : models) {
    if (m.kind == "fm" || m.kind == "si" || m.name == glean) set.push_back(m);
  }
  return set;
}

absl::Status WriteArmReport(const ArmExperiment& ex, const std::vector<client::ModelInfo>& models,
                            const std::vector<ArmTestCase>& tests, const client::SimulatorInfo& sim,
                            const std::vector<ArmRun>& runs,
                            const std::vector<LookAheadRun>& look_ahead) {
  const std::vector<client::ModelInfo> ordered = TableOrder(models);
  std::vector<ModelSummary> summaries;
  summaries.reserve(ordered.size());
  for (const client::ModelInfo& m : ordered) summaries.push_back(Summarise(m, runs));
  const std::vector<client::ModelInfo> comparison = ComparisonSet(ex, ordered);
  std::vector<const ModelSummary*> compared;
  for (const client::ModelInfo& m : comparison) {
    for (const ModelSummary& s : summaries) {
      if (s.info->name == m.name && s.info->version == m.version) compared.push_back(&s);
    }
  }

  Tables tables;
  v1::ArmResults results = ResultsMessage(ex, tests.size(), summaries);
  AddPlanTables(summaries, compared, &tables);
  AddLookAheadTable(ex, comparison, look_ahead, &tables, &results);
  const std::vector<LoopSummary> loops = SummariseLoops(ordered, runs);
  AddClosedLoopResults(ex, loops, &results);
  absl::StrAppend(&tables.md, ClosedLoopTableMd(loops), MissTable(ex, summaries, tests, runs),
                  Notes(ex, summaries, tests.size()));
  GLEAN_ASSIGN_OR_RETURN(const std::string json, ReportJson(results));
  GLEAN_RETURN_IF_ERROR(WriteFileAtomically(ex.out_dir + "/tables.md", tables.md));
  GLEAN_RETURN_IF_ERROR(
      WriteFileAtomically(ex.out_dir + "/tables.csv", WithClosedLoopRows(tables.csv, loops)));
  GLEAN_RETURN_IF_ERROR(WriteFileAtomically(ex.out_dir + "/results.json", json));
  GLEAN_RETURN_IF_ERROR(WriteArmPlots(ex.out_dir, ordered, tests, sim));
  GLEAN_RETURN_IF_ERROR(WriteClosedLoopPlot(ex.out_dir, ordered, tests).status());
  std::printf("%s\nwritten to %s: tables.md, tables.csv, results.json, runs.tsv, *.svg\n",
              tables.md.c_str(), ex.out_dir.c_str());
  return absl::OkStatus();
}

}  // namespace glean::experiments
