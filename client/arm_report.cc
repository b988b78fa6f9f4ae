#include "client/arm_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "base/atomic_file.h"
#include "base/status_macros.h"
#include "client/branching_results.h"
#include "client/svg_plot.h"
#include "models/csv.h"
#include "models/look_ahead.h"

namespace glean::cli {
namespace {

constexpr int kFirstSensoryDim = 8;
// The 17-dim frame (sim/layout.h): the gripper command, the gripper's x, block 0's x; block b's
// xyz start at kFirstBlockX + 3 b.
constexpr int kGripper = 7, kGripperX = 8, kFirstBlockX = 11;
const char* kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e",
                         "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};

std::string RunFile(const std::string& out_dir, const std::string& model, int64_t version, int test,
                    const char* what) {
  return absl::StrFormat("%s/runs/%s_v%d_test%d_%s.csv", out_dir, model, version, test, what);
}

models::Trajectory ToMatrix(const client::Trajectory& t) {
  models::Trajectory m(t.steps, t.dims());
  for (int k = 0; k < t.steps; ++k) {
    for (int d = 0; d < t.dims(); ++d) m(k, d) = t.at(k, d);
  }
  return m;
}

// A run's kept trajectory, when the run was kept (run 0) and the file is there.
bool ReadRunTrajectory(const std::string& path, models::Trajectory* out) {
  absl::StatusOr<std::string> text = ReadFile(path);
  if (!text.ok()) return false;
  absl::StatusOr<models::CsvTable> table = models::ParseCsv(*text);
  if (!table.ok()) return false;
  absl::StatusOr<std::vector<models::Trajectory>> seqs = models::SequencesFromCsv(*table);
  if (!seqs.ok() || seqs->size() != 1) return false;
  *out = (*seqs)[0];
  return true;
}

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
    if (r.model == m.name && r.version == m.version) by_run[r.run].push_back(&r);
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
  return absl::StrCat(absl::StrFormat(format, s.mean), " +- ", absl::StrFormat(format, s.sd));
}

std::string Percent(const ModelSummary& s) {
  return s.episodes == 0 ? "--" : absl::StrFormat("%.1f %%", 100.0 * s.successes / s.episodes);
}

// The paper's meta-prior setting a model name ends in ("arm_strong"), or "" (for "arm_stronger").
std::string MetaPrior(const std::string& name) {
  for (const char* p : {"weak", "intermediate", "strong"}) {
    if (name == p || absl::EndsWith(name, absl::StrCat("_", p))) return p;
  }
  return "";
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
    if (plan(k, kGripper) < 0.5 * plan(0, kGripper)) m.closing_frame = k;
  }
  if (m.closing_frame < 0) return m;
  const int x = kFirstBlockX + 3 * b, k = m.closing_frame;
  const double bx = test.truth(0, x), by = test.truth(0, x + 1);
  m.block_initial_cm = std::hypot(plan(0, x) - bx, plan(0, x + 1) - by);
  m.block_closing_cm = std::hypot(plan(k, x) - bx, plan(k, x + 1) - by);
  m.gripper_cm = std::hypot(plan(k, kGripperX) - bx, plan(k, kGripperX + 1) - by);
  return m;
}

// For each test, the xy distance of its task block from that block's mean position over the
// tests: how far off a plan would be that ignored the first frame's scene.
std::vector<double> SceneMeanMiss(const std::vector<ArmTestCase>& tests) {
  double sum[2][2] = {{0, 0}, {0, 0}};
  for (const ArmTestCase& t : tests) {
    for (int b = 0; b < 2; ++b) {
      sum[b][0] += t.truth(0, kFirstBlockX + 3 * b);
      sum[b][1] += t.truth(0, kFirstBlockX + 3 * b + 1);
    }
  }
  std::vector<double> miss;
  for (const ArmTestCase& t : tests) {
    const int b = t.scene.task_block;
    if (b < 0 || b > 1) continue;
    const int x = kFirstBlockX + 3 * b;
    miss.push_back(std::hypot(t.truth(0, x) - sum[b][0] / tests.size(),
                              t.truth(0, x + 1) - sum[b][1] / tests.size()));
  }
  return miss;
}

// Predicted sensory (top) and motor (bottom) dims over time for one test, one column per model
// and one for the ground truth (the paper's Fig. exp2plangen).
std::string PlanGenerationSvg(const std::vector<std::pair<std::string, models::Trajectory>>& plans,
                              const models::Trajectory& truth) {
  std::vector<std::pair<std::string, const models::Trajectory*>> columns;
  for (const auto& [name, t] : plans) columns.push_back({name, &t});
  columns.push_back({"ground truth", &truth});
  std::vector<Plot> row_sensory, row_motor;
  for (const auto& [name, t] : columns) {
    for (int part = 0; part < 2; ++part) {
      Plot p;
      p.title = absl::StrCat(name, part == 0 ? ": sensory (cm)" : ": motor (deg, gripper)");
      p.x_label = "step";
      p.y_lo = -30, p.y_hi = 120;
      const int from = part == 0 ? kFirstSensoryDim : 0;
      const int to = part == 0 ? 17 : kFirstSensoryDim;
      for (int d = from; d < to; ++d) {
        PlotSeries s;
        s.color = kColors[(d - from) % 10];
        for (int k = 0; k < t->rows(); ++k) s.x.push_back(k), s.y.push_back((*t)(k, d));
        if (name != "ground truth") {
          PlotSeries g = s;
          g.y.clear();
          for (int k = 0; k < truth.rows(); ++k) g.y.push_back(truth(k, d));
          g.dashed = true;
          g.opacity = 0.5;
          p.series.push_back(g);
        }
        p.series.push_back(s);
      }
      (part == 0 ? row_sensory : row_motor).push_back(p);
    }
  }
  std::vector<Plot> all = row_sensory;
  all.insert(all.end(), row_motor.begin(), row_motor.end());
  return RenderSvg(all, static_cast<int>(columns.size()), 320, 260);
}

// Top views of executed episodes, one panel per model: the discs (grey squares of the disc's
// diameter), the gripper's path and the blocks where they ended, in one colour per episode.
std::string ExecutedTopViewSvg(
    const std::vector<std::pair<std::string, std::vector<std::pair<int, models::Trajectory>>>>&
        executed,
    const std::vector<ArmTestCase>& tests, const client::SimulatorInfo& sim) {
  std::vector<Plot> plots;
  for (const auto& [name, episodes] : executed) {
    Plot p;
    p.title = absl::StrCat(name, ": executed (top view)");
    p.x_label = "x (cm)";
    p.y_label = "y (cm)";
    p.x_lo = sim.table_x_min_cm, p.x_hi = sim.table_x_max_cm;
    p.y_lo = sim.table_y_min_cm, p.y_hi = sim.table_y_max_cm;
    for (const auto& [test, frames] : episodes) {
      const std::string color = kColors[test % 10];
      const client::SimScene& scene = tests[test].scene;
      const double r = sim.disc_diameter_cm / 2;
      for (const auto& [x, y] : scene.discs_cm)
        p.rects.push_back({x - r, y - r, x + r, y + r, "#dddddd"});
      PlotSeries gripper;
      gripper.color = color;
      gripper.opacity = 0.7;
      for (int k = 0; k < frames.rows(); ++k) {
        gripper.x.push_back(frames(k, 8)), gripper.y.push_back(frames(k, 9));
      }
      p.series.push_back(gripper);
      // Each block's final footprint, in the episode's colour.
      const double half = sim.block_size_cm / 2;
      for (int b = 0; b < 2; ++b) {
        const int dim = 11 + 3 * b;
        const double x = frames(frames.rows() - 1, dim), y = frames(frames.rows() - 1, dim + 1);
        p.rects.push_back({x - half, y - half, x + half, y + half, color});
      }
    }
    plots.push_back(p);
  }
  return RenderSvg(plots, std::min<int>(3, std::max<size_t>(1, plots.size())), 360, 360);
}

}  // namespace

std::vector<client::ModelInfo> ComparisonSet(const ArmExperiment& ex,
                                             const std::vector<client::ModelInfo>& models) {
  std::string glean = ex.compare_glean;
  if (glean.empty()) {
    for (const client::ModelInfo& m : models) {
      if (m.kind == "glean" && MetaPrior(m.name) == "intermediate") glean = m.name;
    }
  }
  std::vector<client::ModelInfo> set;
  for (const client::ModelInfo& m : models) {
    if (m.kind == "fm" || m.kind == "si" || m.name == glean) set.push_back(m);
  }
  return set;
}

absl::Status SaveRunTrajectories(const std::string& out_dir, const ArmRun& run,
                                 const client::Trajectory& plan,
                                 const client::Trajectory& executed) {
  RETURN_IF_ERROR(WriteFileAtomically(RunFile(out_dir, run.model, run.version, run.test, "plan"),
                                      models::TrajectoryToCsv(ToMatrix(plan), plan.names)));
  if (executed.steps > 0) {
    RETURN_IF_ERROR(
        WriteFileAtomically(RunFile(out_dir, run.model, run.version, run.test, "executed"),
                            models::TrajectoryToCsv(ToMatrix(executed), executed.names)));
  }
  return absl::OkStatus();
}

absl::Status WriteArmReport(const ArmExperiment& ex, const std::vector<client::ModelInfo>& models,
                            const std::vector<ArmTestCase>& tests, const client::SimulatorInfo& sim,
                            const std::vector<ArmRun>& runs,
                            const std::vector<LookAheadRun>& look_ahead) {
  // Tables and plots list GLean by meta-prior (weak, intermediate, strong, others), then SI, FM.
  auto rank = [](const client::ModelInfo& m) {
    if (m.kind != "glean") return m.kind == "si" ? 4 : 5;
    const std::string p = MetaPrior(m.name);
    return p == "weak" ? 0 : p == "intermediate" ? 1 : p == "strong" ? 2 : 3;
  };
  std::vector<client::ModelInfo> ordered = models;
  std::stable_sort(
      ordered.begin(), ordered.end(),
      [&](const client::ModelInfo& a, const client::ModelInfo& b) { return rank(a) < rank(b); });
  std::vector<ModelSummary> summaries;
  for (const client::ModelInfo& m : ordered) summaries.push_back(Summarise(m, runs));

  const std::map<std::string, std::string> paper_exp2 = {
      {"weak", "12.48 | 0.0387 +- 0.00067 | 5.7e-05 +- 7.4e-06"},
      {"intermediate", "4.64 | 0.0230 +- 0.00058 | 6.9e-05 +- 8.6e-06"},
      {"strong", "2.35 | 0.0242 +- 0.00051 | 1.3e-04 +- 1.4e-05"}};
  const std::map<std::string, std::string> paper_exp2sim = {
      {"weak", "51.5 % | 1.74 +- 0.15"},
      {"intermediate", "86.0 % | 1.52 +- 0.07"},
      {"strong", "60.5 % | 2.02 +- 0.11"}};
  const std::map<std::string, std::string> paper_cmp = {
      {"fm", "-- | 0.1504 | 6.8e-03"},
      {"si", "3.32 | 0.0257 +- 0.00085 | 7.8e-05 +- 3.3e-06"},
      {"glean", "4.64 | 0.0230 +- 0.00058 | 6.9e-05 +- 8.6e-06"}};
  const std::map<std::string, std::string> paper_cmpsim = {
      {"fm", "0.0 % | --"}, {"si", "68.0 % | 2.02 +- 0.14"}, {"glean", "86.0 % | 1.52 +- 0.07"}};
  // The paper's cells for a model, or one "--" per cell when the paper has no such model.
  auto lookup = [](const std::map<std::string, std::string>& t, const std::string& key) {
    auto it = t.find(key);
    if (it != t.end()) return it->second;
    const size_t cells = 1 + std::count(t.begin()->second.begin(), t.begin()->second.end(), '|');
    std::vector<std::string> none(cells, "--");
    return absl::StrJoin(none, " | ");
  };

  std::string md, csv =
                      "table,model,version,kind,runs,episodes,kld_pq_sum,kld_pq_mean,rmse,"
                      "rmse_sd,gd,gd_sd,success_pct,error_cm,error_cm_sd\n";
  auto plan_row = [&](const ModelSummary& s, const std::string& paper) {
    return absl::StrCat(
        "| ", s.info->name, " | ", s.runs, " | ",
        absl::StrFormat("%.2f / %.4f", Stats(s.kld_sum).mean, Stats(s.kld_mean).mean), " | ",
        PlusMinus(s.rmse, "%.4f"), " | ", PlusMinus(s.gd, "%.2e"), " | ", paper, " |\n");
  };
  auto sim_row = [&](const ModelSummary& s, const std::string& paper) {
    return absl::StrCat("| ", s.info->name, " | ", s.episodes, " | ", Percent(s), " | ",
                        PlusMinus(s.error_success_cm, "%.2f"), " | ", s.clamped_episodes, " | ",
                        paper, " |\n");
  };
  auto csv_row = [&](const char* table, const ModelSummary& s) {
    const MeanSd r = Stats(s.rmse), g = Stats(s.gd), e = Stats(s.error_success_cm);
    absl::StrAppendFormat(&csv, "%s,%s,%d,%s,%d,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.4g,%.6g,%.6g\n",
                          table, s.info->name, s.info->version, s.info->kind, s.runs, s.episodes,
                          Stats(s.kld_sum).mean, Stats(s.kld_mean).mean, r.mean, r.sd, g.mean, g.sd,
                          s.episodes ? 100.0 * s.successes / s.episodes : 0.0, e.mean, e.sd);
  };
  const char* plan_header =
      "| model | runs | KLD_pq sum / per step | RMSE +- sd | GD +- sd | paper: KLD_pq | RMSE | GD "
      "|\n|---|---|---|---|---|---|---|---|\n";
  const char* sim_header =
      "| model | episodes | success | error at goal (cm, successes) +- sd | plans clamped | paper: "
      "success | error (cm) |\n|---|---|---|---|---|---|---|\n";

  absl::StrAppend(&md, "## exp2: GLean plans by meta-prior, against the ground truth\n\n",
                  plan_header);
  for (const ModelSummary& s : summaries) {
    if (s.info->kind != "glean") continue;
    md += plan_row(s, lookup(paper_exp2, MetaPrior(s.info->name)));
    csv_row("exp2", s);
  }
  absl::StrAppend(&md, "\n## exp2sim: GLean plans executed in glean-sim\n\n", sim_header);
  for (const ModelSummary& s : summaries) {
    if (s.info->kind != "glean") continue;
    md += sim_row(s, lookup(paper_exp2sim, MetaPrior(s.info->name)));
    csv_row("exp2sim", s);
  }
  // The comparison: one GLean model against FM and SI.
  std::vector<const ModelSummary*> cmp;
  for (const client::ModelInfo& m : ComparisonSet(ex, ordered)) {
    for (const ModelSummary& s : summaries) {
      if (s.info->name == m.name && s.info->version == m.version) cmp.push_back(&s);
    }
  }
  if (cmp.size() > 1) {
    absl::StrAppend(&md, "\n## exp2cmp: GLean against FM and SI, plans\n\n", plan_header);
    for (const ModelSummary* s : cmp) {
      md += plan_row(*s, lookup(paper_cmp, s->info->kind));
      csv_row("exp2cmp", *s);
    }
    absl::StrAppend(&md, "\n## exp2cmpsim: GLean against FM and SI, executed\n\n", sim_header);
    for (const ModelSummary* s : cmp) {
      md += sim_row(*s, lookup(paper_cmpsim, s->info->kind));
      csv_row("exp2cmpsim", *s);
    }
  }
  // exp2compare: one-step look-ahead, per model over the tests.
  const std::map<std::string, std::string> paper_compare = {
      {"fm", "0.0119"}, {"si", "0.0107"}, {"glean", "0.0086"}};
  std::vector<std::string> compare_json;
  if (!look_ahead.empty()) {
    absl::StrAppend(&md,
                    "\n## exp2compare: one-step look-ahead prediction, given the demonstration "
                    "so far\n\n| model | tests | RMSE +- sd over tests | s per sequence | paper: "
                    "RMSE |\n|---|---|---|---|---|\n");
    for (const client::ModelInfo& m : ComparisonSet(ex, ordered)) {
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
      absl::StrAppend(&md, "| ", m.name, " | ", rmse.size(), " | ", PlusMinus(rmse, "%.4f"),
                      absl::StrFormat(" | %.2f | ", seconds / rmse.size()),
                      lookup(paper_compare, m.kind), " |\n");
      absl::StrAppendFormat(&csv, "exp2compare,%s,%d,%s,,%d,,,%.6g,%.6g,,,,,\n", m.name, m.version,
                            m.kind, rmse.size(), s.mean, s.sd);
      compare_json.push_back(absl::StrFormat(
          "    {\"name\": \"%s\", \"version\": %d, \"kind\": \"%s\", \"tests\": %d, "
          "\"rmse\": %.6g, \"rmse_sd\": %.6g, \"seconds_per_sequence\": %.4f}",
          m.name, m.version, m.kind, rmse.size(), s.mean, s.sd, seconds / rmse.size()));
    }
    absl::StrAppend(
        &md,
        "\nThe prediction of frame k reads frames 0..k-1 only. FM and SI take the true frames as "
        "their inputs as in training (the sensory channels blended with their own output, 0.9 / "
        "0.1); GLean infers A over the frames so far by error regression (warm-started, ",
        ex.look_ahead_iterations > 0 ? ex.look_ahead_iterations
                                     : models::LookAheadOptions().iterations,
        " Adam iterations per step) and predicts with the prior's mean; SI infers its initial "
        "latent the same way. RMSE over the sensory dims 8-16 of frames 1-79, rescaled to [0, 1] "
        "by the codec range.\n");
  }
  // Where the plans miss, from the kept plans (run 0 of each test).
  std::string miss_md;
  for (const ModelSummary& s : summaries) {
    std::vector<double> initial, closing, gripper;
    int plans = 0, successes = 0;
    for (size_t t = 0; t < tests.size(); ++t) {
      models::Trajectory plan;
      if (!ReadRunTrajectory(RunFile(ex.out_dir, s.info->name, s.info->version, t, "plan"),
                             &plan)) {
        continue;
      }
      ++plans;
      for (const ArmRun& r : runs) {
        if (r.model == s.info->name && r.version == s.info->version &&
            r.test == static_cast<int>(t) && r.run == 0 && r.success) {
          ++successes;
        }
      }
      const PlanMiss m = MissOf(plan, tests[t]);
      if (m.closing_frame < 0) continue;
      initial.push_back(m.block_initial_cm);
      closing.push_back(m.block_closing_cm);
      gripper.push_back(m.gripper_cm);
    }
    if (plans == 0) continue;
    absl::StrAppend(&miss_md, "| ", s.info->name, " | ", plans, " | ", successes, " | ",
                    initial.size(), " | ", PlusMinus(initial, "%.2f"), " | ",
                    PlusMinus(closing, "%.2f"), " | ", PlusMinus(gripper, "%.2f"), " |\n");
  }
  if (!miss_md.empty()) {
    absl::StrAppend(
        &md,
        "\n## Where the plans miss (run 0 of each test)\n\n| model | plans | successes | plans "
        "that close the gripper | task block in the plan at frame 0 (cm) | at the closing "
        "frame | planned gripper at the closing frame |\n|---|---|---|---|---|---|---|\n",
        miss_md,
        "\nxy distance (mean +- sd over plans) from the true task block, which stays where it "
        "is until it is grasped; the closing frame is the first whose gripper command is below "
        "half the initial one. About 2 cm across the fingers is what a grasp tolerates in "
        "glean-sim. A plan that ignored the first frame and put the task block at its mean "
        "position over these tests would be ",
        PlusMinus(SceneMeanMiss(tests), "%.2f"), " cm off.\n");
  }
  absl::StrAppend(&md, "\nFailures named by the simulator (episodes):\n\n");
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
                  tests.size(),
                  " test sequences. The error at goal counts successful episodes "
                  "only, as the paper's does.\n");
  if (ex.hold_frames > 0) {
    absl::StrAppend(&md, "\nBeyond the paper, every plan here also scores the blocks' xyz (dims ",
                    absl::StrJoin(ArmHeldDims(), ", "),
                    ") at their values in the initial frame over frames 1..", ex.hold_frames,
                    " (`--hold_frames ", ex.hold_frames,
                    "`): the blocks stay where they are until the arm reaches them.\n");
  }

  RETURN_IF_ERROR(WriteFileAtomically(ex.out_dir + "/tables.md", md));
  RETURN_IF_ERROR(WriteFileAtomically(ex.out_dir + "/tables.csv", csv));

  // results.json: the set-up and every summary figure.
  std::string json = absl::StrCat("{\n  \"tests\": ", tests.size(), ",\n  \"runs\": ", ex.runs,
                                  ",\n  \"iterations\": ", ex.iterations,
                                  ",\n  \"hold_frames\": ", ex.hold_frames, ",\n  \"hold_dims\": [",
                                  ex.hold_frames > 0 ? absl::StrJoin(ArmHeldDims(), ", ") : "",
                                  "],\n  \"models\": [\n");
  for (size_t i = 0; i < summaries.size(); ++i) {
    const ModelSummary& s = summaries[i];
    const MeanSd r = Stats(s.rmse), g = Stats(s.gd), e = Stats(s.error_success_cm);
    absl::StrAppendFormat(
        &json,
        "    {\"name\": \"%s\", \"version\": %d, \"kind\": \"%s\", \"trained_epochs\": %d, "
        "\"trained_seed\": %d, \"dataset_digest\": \"%s\", \"runs\": %d, \"episodes\": %d, "
        "\"kld_pq_sum\": %.6g, \"kld_pq_mean\": %.6g, \"rmse\": %.6g, \"rmse_sd\": %.6g, "
        "\"gd\": %.6g, \"gd_sd\": %.6g, \"successes\": %d, \"error_cm\": %.6g, "
        "\"error_cm_sd\": %.6g, \"clamped_episodes\": %d, \"plan_s\": %.4f}%s\n",
        s.info->name, s.info->version, s.info->kind, s.info->trained_epochs, s.info->trained_seed,
        s.info->dataset_digest, s.runs, s.episodes, Stats(s.kld_sum).mean, Stats(s.kld_mean).mean,
        r.mean, r.sd, g.mean, g.sd, s.successes, e.mean, e.sd, s.clamped_episodes, s.plan_s,
        i + 1 < summaries.size() ? "," : "");
  }
  absl::StrAppend(&json, "  ],\n  \"look_ahead\": [\n", absl::StrJoin(compare_json, ",\n"),
                  compare_json.empty() ? "" : "\n", "  ]\n}\n");
  RETURN_IF_ERROR(WriteFileAtomically(ex.out_dir + "/results.json", json));

  // Plots from the kept runs (run 0).
  if (!tests.empty()) {
    std::vector<std::pair<std::string, models::Trajectory>> plans;
    std::vector<std::pair<std::string, std::vector<std::pair<int, models::Trajectory>>>> executed;
    for (const client::ModelInfo& m : ordered) {
      models::Trajectory t;
      if (ReadRunTrajectory(RunFile(ex.out_dir, m.name, m.version, 0, "plan"), &t)) {
        plans.push_back({m.name, t});
      }
      std::vector<std::pair<int, models::Trajectory>> episodes;
      for (int k = 0; k < std::min<int>(4, tests.size()); ++k) {
        if (ReadRunTrajectory(RunFile(ex.out_dir, m.name, m.version, k, "executed"), &t)) {
          episodes.push_back({k, t});
        }
      }
      if (!episodes.empty()) executed.push_back({m.name, episodes});
    }
    if (!plans.empty()) {
      RETURN_IF_ERROR(WriteFileAtomically(ex.out_dir + "/plan_generation.svg",
                                          PlanGenerationSvg(plans, tests[0].truth)));
    }
    if (!executed.empty()) {
      RETURN_IF_ERROR(WriteFileAtomically(ex.out_dir + "/executed_top_view.svg",
                                          ExecutedTopViewSvg(executed, tests, sim)));
    }
  }
  std::printf("%s\nwritten to %s: tables.md, tables.csv, results.json, runs.tsv, *.svg\n",
              md.c_str(), ex.out_dir.c_str());
  return absl::OkStatus();
}

}  // namespace glean::cli
