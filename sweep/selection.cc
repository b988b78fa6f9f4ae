#include "sweep/selection.h"

#include <cmath>
#include <map>
#include <tuple>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"

namespace glean::sweep {
namespace {

using glean::v1::SweepCriterion;
using glean::v1::SweepSettingSummary;
using glean::v1::SweepTrialResult;

// Smaller is better: the criterion's figure first, its tie-break second.
std::tuple<double, double> Key(SweepCriterion c, double rmse, double gd, double success) {
  switch (c) {
    case glean::v1::LOWEST_GD:
      return {gd, rmse};
    case glean::v1::HIGHEST_SUCCESS:
      return {-success, rmse};
    default:
      return {rmse, gd};
  }
}

void MeanSd(const std::vector<double>& v, double* mean, double* sd) {
  double m = 0;
  for (double x : v) m += x;
  m /= v.size();
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  *mean = m;
  *sd = v.size() > 1 ? std::sqrt(s / (v.size() - 1)) : 0;
}

double TrialSuccess(const SweepTrialResult& r) {
  return r.episodes() > 0 ? static_cast<double>(r.successes()) / r.episodes() : 0;
}

std::string Setting(const SweepSettingSummary& s) {
  std::vector<std::string> w;
  for (double v : s.meta_prior()) w.push_back(absl::StrFormat("%g", v));
  return absl::StrCat("w = (", absl::StrJoin(w, ", "),
                      "), w_I = ", absl::StrFormat("%g", s.w_init()));
}

std::string Figures(SweepCriterion c, const SweepSettingSummary& s) {
  std::string out =
      absl::StrFormat("RMSE %.4f +- %.4f, GD %.2e", s.rmse_mean(), s.rmse_sd(), s.gd_mean());
  if (c == glean::v1::HIGHEST_SUCCESS) {
    out = absl::StrFormat("success %.1f %%, %s", 100 * s.success_rate(), out);
  }
  return out;
}

}  // namespace

std::string CriterionInWords(SweepCriterion criterion) {
  switch (criterion) {
    case glean::v1::LOWEST_GD:
      return "lowest mean validation GD over the setting's seeds (ties: lower mean RMSE); "
             "within the setting, its trial with the lowest GD";
    case glean::v1::HIGHEST_SUCCESS:
      return "highest validation success in glean-sim over the setting's seeds (ties: lower "
             "mean RMSE); within the setting, its trial with the most successes (ties: lower "
             "RMSE)";
    default:
      return "lowest mean validation RMSE over the setting's seeds (ties: lower mean GD); "
             "within the setting, its trial with the lowest RMSE";
  }
}

absl::StatusOr<Selection> SelectWinner(const glean::v1::SweepPlan& plan,
                                       const std::vector<SweepTrialResult>& results) {
  std::map<int, const SweepTrialResult*> by_trial;
  for (const SweepTrialResult& r : results) by_trial[r.index()] = &r;
  std::vector<int> missing;
  for (const auto& t : plan.trials())
    if (by_trial.count(t.index()) == 0) missing.push_back(t.index());
  if (!missing.empty()) {
    return absl::FailedPreconditionError(
        absl::StrCat("no result for trials ", absl::StrJoin(missing, ", ")));
  }
  const SweepCriterion c = plan.criterion();
  Selection sel;
  sel.criterion = CriterionInWords(c);
  std::map<int, std::vector<const glean::v1::SweepTrial*>> settings;
  for (const auto& t : plan.trials()) settings[t.setting()].push_back(&t);
  for (const auto& [setting, trials] : settings) {
    SweepSettingSummary s;
    s.set_setting(setting);
    for (double w : trials[0]->meta_prior()) s.add_meta_prior(w);
    s.set_w_init(trials[0]->w_init());
    s.set_trials(static_cast<int>(trials.size()));
    std::vector<double> rmse, gd;
    double kld = 0;
    int successes = 0, episodes = 0;
    const glean::v1::SweepTrial* best = nullptr;
    for (const auto* t : trials) {
      const SweepTrialResult& r = *by_trial[t->index()];
      rmse.push_back(r.rmse()), gd.push_back(r.gd());
      kld += r.kld_pq();
      successes += r.successes(), episodes += r.episodes();
      if (best == nullptr ||
          Key(c, r.rmse(), r.gd(), TrialSuccess(r)) < Key(c, by_trial[best->index()]->rmse(),
                                                          by_trial[best->index()]->gd(),
                                                          TrialSuccess(*by_trial[best->index()]))) {
        best = t;
      }
    }
    double mean, sd;
    MeanSd(rmse, &mean, &sd);
    s.set_rmse_mean(mean), s.set_rmse_sd(sd);
    MeanSd(gd, &mean, &sd);
    s.set_gd_mean(mean), s.set_gd_sd(sd);
    s.set_kld_pq_mean(kld / trials.size());
    s.set_success_rate(episodes > 0 ? static_cast<double>(successes) / episodes : 0);
    s.set_best_trial(best->index());
    sel.settings.push_back(std::move(s));
  }
  const SweepSettingSummary* winner = &sel.settings[0];
  const SweepSettingSummary* runner_up = nullptr;
  auto key = [&](const SweepSettingSummary& s) {
    return Key(c, s.rmse_mean(), s.gd_mean(), s.success_rate());
  };
  for (const SweepSettingSummary& s : sel.settings)
    if (key(s) < key(*winner)) winner = &s;
  for (const SweepSettingSummary& s : sel.settings) {
    if (&s != winner && (runner_up == nullptr || key(s) < key(*runner_up))) runner_up = &s;
  }
  sel.winner_setting = winner->setting();
  sel.winner_trial = winner->best_trial();
  sel.why = absl::StrCat("setting ", winner->setting(), " (", Setting(*winner),
                         "): ", Figures(c, *winner), " over ", winner->trials(), " seeds");
  if (runner_up != nullptr) {
    absl::StrAppend(&sel.why, "; next best setting ", runner_up->setting(), " (",
                    Setting(*runner_up), "): ", Figures(c, *runner_up));
  }
  const SweepTrialResult& w = *by_trial[sel.winner_trial];
  absl::StrAppend(&sel.why,
                  absl::StrFormat("; its trial %d (seed %d): RMSE %.4f, GD %.2e", sel.winner_trial,
                                  plan.trials(sel.winner_trial).seed(), w.rmse(), w.gd()));
  return sel;
}

}  // namespace glean::sweep
