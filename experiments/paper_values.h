// The paper's settings and published figures that the experiments' tables print beside ours,
// as numbers (Matsumoto & Tani 2020, Tables exp1w, unddist, tgtdist, plan1, exp2w, exp2,
// exp2sim, exp2cmp, exp2cmpsim and exp2compare).
#ifndef GLEAN_EXPERIMENTS_PAPER_VALUES_H_
#define GLEAN_EXPERIMENTS_PAPER_VALUES_H_

#include <optional>
#include <string>
#include <vector>

namespace glean::experiments {

// The paper's three meta-prior settings, or none of them.
enum class MetaPriorSetting { kWeak, kIntermediate, kStrong, kOther };

// "weak", "intermediate", "strong"; "" for kOther.
const char* SettingName(MetaPriorSetting setting);

// The setting whose per-layer meta-priors w are `meta_prior` (Table exp1w, the 2D networks).
MetaPriorSetting BranchingSetting(const std::vector<double>& meta_prior);
// The same for the arm networks (Table exp2w); a network whose training weighted the first
// frame's error other than 1 (as the paper's) is none of the paper's.
MetaPriorSetting ArmSetting(const std::vector<double>& meta_prior, double initial_frame_weight);

// A goal split: % of generated trajectories in the left and right goal areas.
struct PaperSplit {
  double left_percent = 0, right_percent = 0;
};

// A plan table's row: mean KLD_pq, RMSE and GD, each with its sd where the paper gives one.
struct PaperPlanRow {
  std::optional<double> kld_pq;
  double rmse = 0;
  std::optional<double> rmse_sd;
  double gd = 0;
  std::optional<double> gd_sd;
};

// An executed-plan table's row: success rate and the error at the goal of the successes (cm).
struct PaperSimRow {
  double success_percent = 0;
  std::optional<double> error_cm, error_cm_sd;
};

// The 2D experiment (sec. 3.1) by setting; nullopt for kOther.
std::optional<PaperSplit> PaperPriorSplit(MetaPriorSetting setting);       // Table unddist
std::optional<PaperSplit> PaperTargetSplit(MetaPriorSetting setting);      // Table tgtdist
std::optional<PaperPlanRow> PaperBranchingPlan(MetaPriorSetting setting);  // Table plan1

// The arm experiment (sec. 3.2-3.3): GLean by setting, and the comparison by model kind
// ("glean" is the intermediate network, "fm", "si"); nullopt where the paper has no such row.
std::optional<PaperPlanRow> PaperArmPlan(MetaPriorSetting setting);        // Table exp2
std::optional<PaperSimRow> PaperArmSim(MetaPriorSetting setting);          // Table exp2sim
std::optional<PaperPlanRow> PaperComparisonPlan(const std::string& kind);  // Table exp2cmp
std::optional<PaperSimRow> PaperComparisonSim(const std::string& kind);    // Table exp2cmpsim
std::optional<double> PaperLookAheadRmse(const std::string& kind);         // exp2compare

// The Markdown cells of a row as the paper prints it ("12.48 | 0.0387 +- 0.00067 | 5.7e-05 +-
// 7.4e-06"); one "--" per cell for a missing row, "--" for a missing value.
std::string SplitCell(const std::optional<PaperSplit>& split);  // "38.3 / 61.7", "-"
std::string PlanCells(const std::optional<PaperPlanRow>& row);
std::string SimCells(const std::optional<PaperSimRow>& row);
std::string LookAheadCell(const std::optional<double>& rmse);

}  // namespace glean::experiments

#endif  // GLEAN_EXPERIMENTS_PAPER_VALUES_H_
