#include "experiments/paper_values.h"

#include <cmath>
#include <cstddef>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "base/format_number.h"

namespace glean::experiments {
namespace {

constexpr MetaPriorSetting kSettings[] = {MetaPriorSetting::kWeak, MetaPriorSetting::kIntermediate,
                                          MetaPriorSetting::kStrong};

// Per setting (weak, intermediate, strong), the meta-prior of each layer.
const std::vector<double> kBranchingMetaPrior[] = {
    {0.00001, 0.000005}, {0.01, 0.005}, {0.2, 0.1}};  // Table exp1w
const std::vector<double> kArmMetaPrior[] = {
    {0.0004, 0.0002, 0.0001}, {0.0008, 0.0004, 0.0002}, {0.002, 0.001, 0.0005}};  // Table exp2w

bool SameWeights(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::abs(a[i] - b[i]) > 1e-9 * std::abs(b[i])) return false;
  }
  return true;
}

MetaPriorSetting Match(const std::vector<double>& meta_prior, const std::vector<double> table[]) {
  for (int s = 0; s < 3; ++s) {
    if (SameWeights(meta_prior, table[s])) return kSettings[s];
  }
  return MetaPriorSetting::kOther;
}

template <typename Row>
std::optional<Row> BySetting(MetaPriorSetting setting, const Row (&rows)[3]) {
  if (setting == MetaPriorSetting::kOther) return std::nullopt;
  return rows[static_cast<int>(setting)];
}

// By kind: fm, si, glean (the intermediate network).
template <typename Row>
std::optional<Row> ByKind(const std::string& kind, const Row (&rows)[3]) {
  if (kind == "fm") return rows[0];
  if (kind == "si") return rows[1];
  if (kind == "glean") return rows[2];
  return std::nullopt;
}

std::string PlusMinus(const char* format, double mean, const std::optional<double>& sd,
                      const char* sd_format) {
  std::string cell = FormatNumber(format, mean);
  if (sd.has_value()) absl::StrAppend(&cell, " +- ", FormatNumber(sd_format, *sd));
  return cell;
}

}  // namespace

const char* SettingName(MetaPriorSetting setting) {
  switch (setting) {
    case MetaPriorSetting::kWeak:
      return "weak";
    case MetaPriorSetting::kIntermediate:
      return "intermediate";
    case MetaPriorSetting::kStrong:
      return "strong";
    case MetaPriorSetting::kOther:
      break;
  }
  return "";
}

MetaPriorSetting BranchingSetting(const std::vector<double>& meta_prior) {
  return Match(meta_prior, kBranchingMetaPrior);
}

MetaPriorSetting ArmSetting(const std::vector<double>& meta_prior, double initial_frame_weight) {
  if (initial_frame_weight != 1) return MetaPriorSetting::kOther;
  return Match(meta_prior, kArmMetaPrior);
}

std::optional<PaperSplit> PaperPriorSplit(MetaPriorSetting setting) {
  static const PaperSplit rows[3] = {{38.3, 61.7}, {46.7, 53.3}, {55.0, 45.0}};
  return BySetting(setting, rows);
}

std::optional<PaperSplit> PaperTargetSplit(MetaPriorSetting setting) {
  static const PaperSplit rows[3] = {{56.7, 43.3}, {70.0, 30.0}, {100.0, 0.0}};
  return BySetting(setting, rows);
}

std::optional<PaperPlanRow> PaperBranchingPlan(MetaPriorSetting setting) {
  static const PaperPlanRow rows[3] = {{159.1, 0.0615, 0.0042, 5.2e-06, 2.1e-06},
                                       {3.36, 0.0344, 0.0021, 7.8e-05, 1.9e-05},
                                       {0.17, 0.0375, 0.0015, 6.7e-04, 8.8e-05}};
  return BySetting(setting, rows);
}

std::optional<PaperPlanRow> PaperArmPlan(MetaPriorSetting setting) {
  static const PaperPlanRow rows[3] = {{12.48, 0.0387, 0.00067, 5.7e-05, 7.4e-06},
                                       {4.64, 0.0230, 0.00058, 6.9e-05, 8.6e-06},
                                       {2.35, 0.0242, 0.00051, 1.3e-04, 1.4e-05}};
  return BySetting(setting, rows);
}

std::optional<PaperSimRow> PaperArmSim(MetaPriorSetting setting) {
  static const PaperSimRow rows[3] = {{51.5, 1.74, 0.15}, {86.0, 1.52, 0.07}, {60.5, 2.02, 0.11}};
  return BySetting(setting, rows);
}

std::optional<PaperPlanRow> PaperComparisonPlan(const std::string& kind) {
  static const PaperPlanRow rows[3] = {{std::nullopt, 0.1504, std::nullopt, 6.8e-03, std::nullopt},
                                       {3.32, 0.0257, 0.00085, 7.8e-05, 3.3e-06},
                                       {4.64, 0.0230, 0.00058, 6.9e-05, 8.6e-06}};
  return ByKind(kind, rows);
}

std::optional<PaperSimRow> PaperComparisonSim(const std::string& kind) {
  static const PaperSimRow rows[3] = {
      {0.0, std::nullopt, std::nullopt}, {68.0, 2.02, 0.14}, {86.0, 1.52, 0.07}};
  return ByKind(kind, rows);
}

std::optional<double> PaperLookAheadRmse(const std::string& kind) {
  static const double rows[3] = {0.0119, 0.0107, 0.0086};
  return ByKind(kind, rows);
}

std::string SplitCell(const std::optional<PaperSplit>& split) {
  if (!split.has_value()) return "-";
  return absl::StrFormat("%.1f / %.1f", split->left_percent, split->right_percent);
}

// KLD_pq as the paper rounds it (%g: 159.1, 3.36), RMSE to 4 decimals, sds to 2 significant
// digits, GD in scientific notation.
std::string PlanCells(const std::optional<PaperPlanRow>& row) {
  if (!row.has_value()) return "-- | -- | --";
  return absl::StrCat(row->kld_pq.has_value() ? absl::StrFormat("%g", *row->kld_pq) : "--", " | ",
                      PlusMinus("%.4f", row->rmse, row->rmse_sd, "%.2g"), " | ",
                      PlusMinus("%.1e", row->gd, row->gd_sd, "%.1e"));
}

std::string SimCells(const std::optional<PaperSimRow>& row) {
  if (!row.has_value()) return "-- | --";
  return absl::StrCat(absl::StrFormat("%.1f %%", row->success_percent), " | ",
                      row->error_cm.has_value()
                          ? PlusMinus("%.2f", *row->error_cm, row->error_cm_sd, "%.2f")
                          : "--");
}

std::string LookAheadCell(const std::optional<double>& rmse) {
  return rmse.has_value() ? absl::StrFormat("%.4f", *rmse) : "--";
}

}  // namespace glean::experiments
