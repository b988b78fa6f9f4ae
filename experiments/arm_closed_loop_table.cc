#include "experiments/arm_closed_loop_table.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "experiments/arm_scoring.h"

namespace glean::experiments {
namespace {

constexpr char kColumns[] =
    "mode,error_cm_sem,executed_rmse,executed_gd,step_s_median,step_s_p99,round_trip_s_median,"
    "round_trip_s_p99,steps,deadline_misses,late_frames,clamped_values,perturbations_applied,"
    "perturbations_not_applied";

// Mean and standard error of the mean (sample sd / sqrt(n)).
void MeanSem(const std::vector<double>& v, double* mean, double* sem) {
  *mean = 0, *sem = 0;
  if (v.empty()) return;
  for (double x : v) *mean += x;
  *mean /= v.size();
  if (v.size() < 2) return;
  double ss = 0;
  for (double x : v) ss += (x - *mean) * (x - *mean);
  *sem = std::sqrt(ss / (v.size() - 1) / v.size());
}

LoopSummary Summarise(const client::ModelInfo& m, const std::string& mode,
                      const std::vector<const ArmRun*>& runs) {
  LoopSummary s;
  s.info = &m;
  s.mode = mode;
  std::set<int> seeds;
  std::vector<double> errors, step_medians, trip_medians;
  for (const ArmRun* r : runs) {
    seeds.insert(r->run);
    ++s.episodes;
    if (r->success) ++s.successes, errors.push_back(r->placement_error_cm);
    s.rmse += r->rmse, s.gd += r->gd;
    s.executed_rmse += r->executed_rmse, s.executed_gd += r->executed_gd;
    if (r->steps > 0) {
      step_medians.push_back(r->step_s_median);
      trip_medians.push_back(r->round_trip_s_median);
      s.step_s_p99 = std::max(s.step_s_p99, r->step_s_p99);
      s.round_trip_s_p99 = std::max(s.round_trip_s_p99, r->round_trip_s_p99);
    }
    s.steps += r->steps;
    s.deadline_misses += r->deadline_misses;
    s.late_frames += r->late_frames;
    s.clamped_values += r->clamped_values;
    s.perturbations_applied += r->perturbations_applied;
    s.perturbations_not_applied += r->perturbations_not_applied;
  }
  s.runs = static_cast<int>(seeds.size());
  if (s.episodes > 0) {
    s.rmse /= s.episodes, s.gd /= s.episodes;
    s.executed_rmse /= s.episodes, s.executed_gd /= s.episodes;
  }
  MeanSem(errors, &s.error_cm, &s.error_cm_sem);
  s.step_s_median = Quantile(step_medians, 0.5);
  s.round_trip_s_median = Quantile(trip_medians, 0.5);
  return s;
}

std::string Milliseconds(double seconds) { return absl::StrFormat("%.1f", 1e3 * seconds); }

}  // namespace

std::vector<LoopSummary> SummariseLoops(const std::vector<client::ModelInfo>& models,
                                        const std::vector<ArmRun>& runs) {
  std::vector<LoopSummary> out;
  for (const client::ModelInfo& m : models) {
    std::set<std::string> closed_jobs;
    for (const ArmRun& r : runs) {
      if (r.model == m.name && r.version == m.version && r.mode == "closed") {
        closed_jobs.insert(r.Key());
      }
    }
    if (closed_jobs.empty()) continue;
    for (const char* mode : {"open", "closed"}) {
      std::vector<const ArmRun*> of_mode;
      for (const ArmRun& r : runs) {
        if (r.model == m.name && r.version == m.version && r.mode == mode &&
            closed_jobs.count(r.Key()) > 0) {
          of_mode.push_back(&r);
        }
      }
      out.push_back(Summarise(m, mode, of_mode));
    }
  }
  return out;
}

std::string ClosedLoopTableMd(const std::vector<LoopSummary>& summaries) {
  if (summaries.empty()) return "";
  std::string md =
      "\n## Closed loop beside open loop\n\n| model | loop | episodes | success | error at goal "
      "(cm, successes) +- sem | plan RMSE | plan GD | executed RMSE | executed GD | step (ms): "
      "median / p99 | round trip (ms): median / p99 | deadline misses / steps | late frames | "
      "values clamped | perturbations applied / not |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const LoopSummary& s : summaries) {
    const bool closed = s.mode == "closed";
    absl::StrAppend(
        &md, "| ", s.info->name, " | ", s.mode, " | ", s.episodes, " | ",
        s.episodes == 0 ? "--" : absl::StrFormat("%.1f %%", 100.0 * s.successes / s.episodes),
        " | ",
        s.successes == 0 ? "--" : absl::StrFormat("%.2f +- %.2f", s.error_cm, s.error_cm_sem),
        absl::StrFormat(" | %.4f | %.2e | %.4f | %.2e | ", s.rmse, s.gd, s.executed_rmse,
                        s.executed_gd),
        closed ? Milliseconds(s.step_s_median) + " / " + Milliseconds(s.step_s_p99) : "--", " | ",
        closed ? Milliseconds(s.round_trip_s_median) + " / " + Milliseconds(s.round_trip_s_p99)
               : "--",
        " | ", closed ? absl::StrCat(s.deadline_misses, " / ", s.steps) : "--", " | ",
        closed ? absl::StrCat(s.late_frames) : "--", " | ", s.clamped_values, " | ",
        s.perturbations_applied, " / ", s.perturbations_not_applied, " |\n");
  }
  absl::StrAppend(
      &md,
      "\nBoth loops of a job start from the same first plan: the control session's first step "
      "is the offline plan, executed blind in the open loop; the closed loop replans after "
      "every observed frame and executes the next frame of each plan. The plan RMSE and GD of "
      "the closed loop score its last plan (frames 0..T-1: the reconstruction of what was "
      "observed); the executed ones score the frames the simulator recorded. Step: the "
      "server's time from an observation's arrival to its reply; round trip: the client's "
      "(the median of the runs' medians; p99: the highest of the runs' p99s). Late frames: "
      "commands that reached a --real_time glean-sim after their frame's time. Values clamped: "
      "commands clamped into the joint limits and, in the closed loop, observed values clamped "
      "into the model's codec range before they reach the planner (a block knocked off the "
      "table). Closed-loop plans: [closed_loop.svg](closed_loop.svg).\n");
  return md;
}

std::string ClosedLoopCsvColumns() { return kColumns; }

std::string ClosedLoopCsvRow(const LoopSummary& s) {
  return absl::StrFormat(
      "closed_loop,%s,%d,%s,%d,%d,,,%.6g,,%.6g,,%.4g,%.6g,,%s,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,"
      "%d,%d,%d,%d,%d,%d\n",
      s.info->name, s.info->version, s.info->kind, s.runs, s.episodes, s.rmse, s.gd,
      s.episodes ? 100.0 * s.successes / s.episodes : 0.0, s.error_cm, s.mode, s.error_cm_sem,
      s.executed_rmse, s.executed_gd, s.step_s_median, s.step_s_p99, s.round_trip_s_median,
      s.round_trip_s_p99, s.steps, s.deadline_misses, s.late_frames, s.clamped_values,
      s.perturbations_applied, s.perturbations_not_applied);
}

std::string ClosedLoopCsvBlanks() {
  return std::string(std::count(kColumns, kColumns + sizeof(kColumns) - 1, ',') + 1, ',');
}

}  // namespace glean::experiments
