#include "experiments/arm_runs.h"

#include <algorithm>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"

namespace glean::experiments {
namespace {

// The fields of runs.tsv before the closed loop, and now.
constexpr int kOpenLoopFields = 14;
constexpr int kBeforeGraspFields = 26;
constexpr int kFields = 29;

constexpr char kOpenLoopHeader[] =
    "model\tversion\tkind\ttest\trun\trmse\tgd\tkld_pq_sum\tkld_pq_mean\tplan_s\tsuccess\t"
    "placement_error_cm\tclamped_values\tfailures";

absl::Status BadField(const char* field, absl::string_view value) {
  return absl::InvalidArgumentError(absl::StrCat("runs.tsv: field ", field, " = '", value, "'"));
}

}  // namespace

std::string ArmRun::Key() const { return absl::StrCat(model, "/", version, "/", test, "/", run); }

std::string ArmRunsHeader() {
  return absl::StrCat(kOpenLoopHeader,
                      "\tmode\texecuted_rmse\texecuted_gd\tsteps\tstep_s_median\tstep_s_p99\t"
                      "round_trip_s_median\tround_trip_s_p99\tdeadline_misses\tlate_frames\t"
                      "perturbations_applied\tperturbations_not_applied\tgrasp_frame\t"
                      "grasp_offset_x_cm\tgrasp_offset_y_cm");
}

std::string ArmRunToLine(const ArmRun& r) {
  return absl::StrCat(
      absl::StrFormat("%s\t%d\t%s\t%d\t%d\t%.17g\t%.17g\t%.17g\t%.17g\t%.6f\t%d\t%.17g\t%d\t%s",
                      r.model, r.version, r.kind, r.test, r.run, r.rmse, r.gd, r.kld_pq_sum,
                      r.kld_pq_mean, r.plan_s, r.success ? 1 : 0, r.placement_error_cm,
                      r.clamped_values, r.failures.empty() ? "-" : r.failures),
      absl::StrFormat("\t%s\t%.17g\t%.17g\t%d\t%.6g\t%.6g\t%.6g\t%.6g\t%d\t%d\t%d\t%d", r.mode,
                      r.executed_rmse, r.executed_gd, r.steps, r.step_s_median, r.step_s_p99,
                      r.round_trip_s_median, r.round_trip_s_p99, r.deadline_misses, r.late_frames,
                      r.perturbations_applied, r.perturbations_not_applied),
      absl::StrFormat("\t%d\t%.6g\t%.6g", r.grasp_frame, r.grasp_offset_x_cm, r.grasp_offset_y_cm));
}

absl::StatusOr<ArmRun> ArmRunFromLine(absl::string_view line) {
  std::vector<absl::string_view> f = absl::StrSplit(line, '\t');
  if (f.size() != kFields && f.size() != kBeforeGraspFields && f.size() != kOpenLoopFields) {
    return absl::InvalidArgumentError(absl::StrCat(
        "runs.tsv: a line has ", f.size(), " fields, need ", kFields, " (or ", kBeforeGraspFields,
        " before the grasp columns, ", kOpenLoopFields, " before the mode column)"));
  }
  ArmRun r;
  r.model = std::string(f[0]);
  r.kind = std::string(f[2]);
  int success = 0;
  if (!absl::SimpleAtoi(f[1], &r.version)) return BadField("version", f[1]);
  if (!absl::SimpleAtoi(f[3], &r.test)) return BadField("test", f[3]);
  if (!absl::SimpleAtoi(f[4], &r.run)) return BadField("run", f[4]);
  if (!absl::SimpleAtod(f[5], &r.rmse)) return BadField("rmse", f[5]);
  if (!absl::SimpleAtod(f[6], &r.gd)) return BadField("gd", f[6]);
  if (!absl::SimpleAtod(f[7], &r.kld_pq_sum)) return BadField("kld_pq_sum", f[7]);
  if (!absl::SimpleAtod(f[8], &r.kld_pq_mean)) return BadField("kld_pq_mean", f[8]);
  if (!absl::SimpleAtod(f[9], &r.plan_s)) return BadField("plan_s", f[9]);
  if (!absl::SimpleAtoi(f[10], &success) || (success != 0 && success != 1)) {
    return BadField("success", f[10]);
  }
  r.success = success == 1;
  if (!absl::SimpleAtod(f[11], &r.placement_error_cm)) return BadField("placement_error_cm", f[11]);
  if (!absl::SimpleAtoi(f[12], &r.clamped_values)) return BadField("clamped_values", f[12]);
  r.failures = f[13] == "-" ? "" : std::string(f[13]);
  if (f.size() == kOpenLoopFields) return r;
  r.mode = std::string(f[14]);
  if (r.mode != "open" && r.mode != "closed") return BadField("mode", f[14]);
  if (!absl::SimpleAtod(f[15], &r.executed_rmse)) return BadField("executed_rmse", f[15]);
  if (!absl::SimpleAtod(f[16], &r.executed_gd)) return BadField("executed_gd", f[16]);
  if (!absl::SimpleAtoi(f[17], &r.steps)) return BadField("steps", f[17]);
  if (!absl::SimpleAtod(f[18], &r.step_s_median)) return BadField("step_s_median", f[18]);
  if (!absl::SimpleAtod(f[19], &r.step_s_p99)) return BadField("step_s_p99", f[19]);
  if (!absl::SimpleAtod(f[20], &r.round_trip_s_median)) {
    return BadField("round_trip_s_median", f[20]);
  }
  if (!absl::SimpleAtod(f[21], &r.round_trip_s_p99)) return BadField("round_trip_s_p99", f[21]);
  if (!absl::SimpleAtoi(f[22], &r.deadline_misses)) return BadField("deadline_misses", f[22]);
  if (!absl::SimpleAtoi(f[23], &r.late_frames)) return BadField("late_frames", f[23]);
  if (!absl::SimpleAtoi(f[24], &r.perturbations_applied)) {
    return BadField("perturbations_applied", f[24]);
  }
  if (!absl::SimpleAtoi(f[25], &r.perturbations_not_applied)) {
    return BadField("perturbations_not_applied", f[25]);
  }
  if (f.size() == kBeforeGraspFields) return r;
  if (!absl::SimpleAtoi(f[26], &r.grasp_frame)) return BadField("grasp_frame", f[26]);
  if (!absl::SimpleAtod(f[27], &r.grasp_offset_x_cm)) return BadField("grasp_offset_x_cm", f[27]);
  if (!absl::SimpleAtod(f[28], &r.grasp_offset_y_cm)) return BadField("grasp_offset_y_cm", f[28]);
  return r;
}

absl::StatusOr<std::vector<ArmRun>> ParseArmRuns(absl::string_view text) {
  std::vector<ArmRun> runs;
  std::vector<absl::string_view> lines = absl::StrSplit(text, '\n');
  // A file that does not end in a newline was cut mid-line.
  if (!lines.empty()) lines.pop_back();
  size_t fields = kFields;
  for (size_t i = 0; i < lines.size(); ++i) {
    if (i == 0) {
      if (lines[0] == kOpenLoopHeader) {
        fields = kOpenLoopFields;
      } else if (lines[0] != ArmRunsHeader()) {
        return absl::InvalidArgumentError("runs.tsv: the first line is not the runs header");
      }
      continue;
    }
    const size_t count = std::count(lines[i].begin(), lines[i].end(), '\t') + 1;
    if (count != fields) {
      return absl::InvalidArgumentError(absl::StrCat("line ", i + 1, ": runs.tsv: ", count,
                                                     " fields under a header of ", fields));
    }
    absl::StatusOr<ArmRun> run = ArmRunFromLine(lines[i]);
    if (!run.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("line ", i + 1, ": ", run.status().message()));
    }
    runs.push_back(*std::move(run));
  }
  return runs;
}

}  // namespace glean::experiments
