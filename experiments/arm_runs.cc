#include "experiments/arm_runs.h"

#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"

namespace glean::experiments {
namespace {

constexpr int kFields = 14;

absl::Status BadField(const char* field, absl::string_view value) {
  return absl::InvalidArgumentError(absl::StrCat("runs.tsv: field ", field, " = '", value, "'"));
}

}  // namespace

std::string ArmRun::Key() const { return absl::StrCat(model, "/", version, "/", test, "/", run); }

std::string ArmRunsHeader() {
  return "model\tversion\tkind\ttest\trun\trmse\tgd\tkld_pq_sum\tkld_pq_mean\tplan_s\tsuccess\t"
         "placement_error_cm\tclamped_values\tfailures";
}

std::string ArmRunToLine(const ArmRun& r) {
  return absl::StrFormat("%s\t%d\t%s\t%d\t%d\t%.17g\t%.17g\t%.17g\t%.17g\t%.6f\t%d\t%.17g\t%d\t%s",
                         r.model, r.version, r.kind, r.test, r.run, r.rmse, r.gd, r.kld_pq_sum,
                         r.kld_pq_mean, r.plan_s, r.success ? 1 : 0, r.placement_error_cm,
                         r.clamped_values, r.failures.empty() ? "-" : r.failures);
}

absl::StatusOr<ArmRun> ArmRunFromLine(absl::string_view line) {
  std::vector<absl::string_view> f = absl::StrSplit(line, '\t');
  if (f.size() != kFields) {
    return absl::InvalidArgumentError(
        absl::StrCat("runs.tsv: a line has ", f.size(), " fields, need ", kFields));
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
  return r;
}

absl::StatusOr<std::vector<ArmRun>> ParseArmRuns(absl::string_view text) {
  std::vector<ArmRun> runs;
  std::vector<absl::string_view> lines = absl::StrSplit(text, '\n');
  // A file that does not end in a newline was cut mid-line.
  if (!lines.empty()) lines.pop_back();
  for (size_t i = 0; i < lines.size(); ++i) {
    if (i == 0) {
      if (lines[0] != ArmRunsHeader()) {
        return absl::InvalidArgumentError("runs.tsv: the first line is not the runs header");
      }
      continue;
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
