#include "sweep/sweep_report.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "base/atomic_file.h"
#include "base/status_macros.h"
#include "experiments/report_json.h"
#include "experiments/svg_plot.h"
#include "models/io/text_proto.h"
#include "sweep/sweep_grid.h"

namespace glean::sweep {
namespace {

using glean::v1::SweepPlan;
using glean::v1::SweepSettingSummary;
using glean::v1::SweepTrialResult;

const char* const kSeedColors[] = {"#9ecae1", "#a1d99b", "#fdae6b", "#bcbddc", "#d9d9d9"};

std::string Ws(const google::protobuf::RepeatedField<double>& w) {
  std::vector<std::string> parts;
  for (double v : w) parts.push_back(absl::StrFormat("%g", v));
  return absl::StrJoin(parts, ", ");
}

bool Simulated(const SweepPlan& plan) { return !plan.sim_address().empty(); }

std::map<int, const SweepTrialResult*> ByTrial(const std::vector<SweepTrialResult>& results) {
  std::map<int, const SweepTrialResult*> out;
  for (const SweepTrialResult& r : results) out[r.index()] = &r;
  return out;
}

// Where a marked value falls among the settings' layer-1 meta-priors.
std::string PlaceMark(const glean::v1::MarkedMetaPrior& mark, const Selection& sel) {
  const SweepSettingSummary* below = nullptr;
  const SweepSettingSummary* above = nullptr;
  for (const SweepSettingSummary& s : sel.settings) {
    const double w = s.meta_prior(0);
    if (std::abs(w - mark.meta_prior()) <= 1e-9 * mark.meta_prior()) {
      return absl::StrFormat("on the grid: setting %d, validation RMSE %.4f, GD %.2e%s",
                             s.setting(), s.rmse_mean(), s.gd_mean(),
                             s.setting() == sel.winner_setting ? " (the winner)" : "");
    }
    if (w < mark.meta_prior() && (below == nullptr || w > below->meta_prior(0))) below = &s;
    if (w > mark.meta_prior() && (above == nullptr || w < above->meta_prior(0))) above = &s;
  }
  auto describe = [&](const SweepSettingSummary* s) {
    return absl::StrFormat("setting %d (w1 = %g: RMSE %.4f, GD %.2e%s)", s->setting(),
                           s->meta_prior(0), s->rmse_mean(), s->gd_mean(),
                           s->setting() == sel.winner_setting ? ", the winner" : "");
  };
  if (below != nullptr && above != nullptr) {
    return absl::StrCat("between ", describe(below), " and ", describe(above));
  }
  if (below != nullptr) return absl::StrCat("above the grid; nearest ", describe(below));
  if (above != nullptr) return absl::StrCat("below the grid; nearest ", describe(above));
  return "no setting to compare with";
}

std::string Markdown(const SweepPlan& plan, const std::vector<SweepTrialResult>& results,
                     const Selection& sel) {
  glean::v1::TrainConfig base;
  (void)models::ParseTextProto(plan.base_config_text(), "base config", &base);
  const bool sim = Simulated(plan);
  const int runs = std::max(1, plan.config().scoring().runs());
  std::string md = absl::StrCat("# Sweep ", plan.id(), "\n\n");
  absl::StrAppend(&md, "Grid: ", GridInWords(plan.config(), base), " (", plan.trials_size(),
                  " trials).\n\n");
  absl::StrAppend(
      &md, "Base config `", plan.config().base_config(), "`, trained on ",
      plan.sequences() - plan.validation_sequences_size(), " of the ", plan.sequences(),
      " sequences of `",
      plan.config().train_data().empty() ? base.train_data() : plan.config().train_data(),
      "`; validated on the other ", plan.validation_sequences_size(), " (sequences ",
      absl::StrJoin(plan.validation_sequences(), ", "), ", held out with seed ",
      plan.config().validation().seed(), "). Each trial plans ",
      runs == 1 ? "once (seed 0)" : absl::StrCat(runs, " times (seeds 0..", runs - 1, ")"),
      " per validation sequence, from its first frame to its last frame's goal dims",
      sim ? ", and executes each plan in glean-sim" : "", ".\n\n");
  absl::StrAppend(&md, "**Criterion**: ", sel.criterion, ".\n\n");
  absl::StrAppend(&md, "**Winner**: trial ", sel.winner_trial, ", ", sel.why, ".\n\n");
  absl::StrAppend(&md, "![validation figures against the meta-prior](validation.svg)\n\n");
  if (plan.config().marks_size() > 0) {
    absl::StrAppend(&md, "## Marked settings\n\n");
    for (const auto& mark : plan.config().marks()) {
      absl::StrAppend(&md, "* ", mark.label(), " (w1 = ", absl::StrFormat("%g", mark.meta_prior()),
                      "): ", PlaceMark(mark, sel), "\n");
    }
    absl::StrAppend(&md, "\n");
  }
  absl::StrAppend(&md,
                  "## Settings (mean +- sd over seeds)\n\n| setting | w per layer | w_I | "
                  "seeds | RMSE | GD | KLD_pq |",
                  sim ? " success |" : "", " best trial |\n|---|---|---|---|---|---|---|",
                  sim ? "---|" : "", "---|\n");
  for (const SweepSettingSummary& s : sel.settings) {
    const bool won = s.setting() == sel.winner_setting;
    absl::StrAppend(&md, "| ", won ? "**" : "", s.setting(), won ? "**" : "", " | ",
                    Ws(s.meta_prior()), " | ", absl::StrFormat("%g", s.w_init()), " | ", s.trials(),
                    " | ",
                    absl::StrFormat("%.4f +- %.4f | %.2e +- %.1e | %.2f |", s.rmse_mean(),
                                    s.rmse_sd(), s.gd_mean(), s.gd_sd(), s.kld_pq_mean()),
                    sim ? absl::StrFormat(" %.1f %% |", 100 * s.success_rate()) : "", " ",
                    s.best_trial(), " |\n");
  }
  absl::StrAppend(&md,
                  "\n## Trials\n\n| trial | setting | w per layer | w_I | seed | RMSE | GD | "
                  "KLD_pq |",
                  sim ? " successes |" : "",
                  " REC/T (training) | training s | scoring s |\n|---|---|---|---|---|---|---|---|",
                  sim ? "---|" : "", "---|---|---|\n");
  const auto by_trial = ByTrial(results);
  for (const auto& t : plan.trials()) {
    const SweepTrialResult& r = *by_trial.at(t.index());
    absl::StrAppend(&md, "| ", t.index(), " | ", t.setting(), " | ", Ws(t.meta_prior()), " | ",
                    absl::StrFormat("%g", t.w_init()), " | ", t.seed(), " | ",
                    absl::StrFormat("%.4f | %.2e | %.2f |", r.rmse(), r.gd(), r.kld_pq()),
                    sim ? absl::StrFormat(" %d of %d |", r.successes(), r.episodes()) : "",
                    absl::StrFormat(" %.4f | %.1f | %.1f |\n", r.final_reconstruction(),
                                    r.train_wall_s(), r.score_wall_s()));
  }
  return md;
}

// Two panels against log10 of layer 1's meta-prior: validation RMSE and log10 GD; per seed thin
// lines, the settings' mean thick, the marks dashed.
std::string Svg(const SweepPlan& plan, const std::vector<SweepTrialResult>& results,
                const Selection& sel) {
  const auto by_trial = ByTrial(results);
  // Settings that share everything but w1 form one line.
  std::map<std::string, std::vector<const SweepSettingSummary*>> lines;
  for (const SweepSettingSummary& s : sel.settings) {
    std::string key = absl::StrFormat("w_I %g", s.w_init());
    for (int l = 1; l < s.meta_prior_size(); ++l)
      absl::StrAppend(&key,
                      absl::StrFormat(" w%d/w1 %.6g", l + 1, s.meta_prior(l) / s.meta_prior(0)));
    lines[key].push_back(&s);
  }
  experiments::Plot rmse, gd;
  rmse.title = "validation RMSE", rmse.x_label = "log10 w1", rmse.y_label = "RMSE";
  gd.title = "validation GD", gd.x_label = "log10 w1", gd.y_label = "log10 GD";
  double rmse_lo = 1e300, rmse_hi = -1e300, gd_lo = 1e300, gd_hi = -1e300;
  const char* const kMeanColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd"};
  int line = 0;
  for (const auto& [key, settings] : lines) {
    experiments::PlotSeries mean_rmse, mean_gd;
    mean_rmse.color = mean_gd.color = kMeanColors[line % 4];
    mean_rmse.width = mean_gd.width = 2.5;
    mean_rmse.label = mean_gd.label = lines.size() > 1 ? key : "mean over seeds";
    std::map<uint64_t, experiments::PlotSeries> seed_rmse, seed_gd;
    for (const SweepSettingSummary* s : settings) {
      const double x = std::log10(std::max(s->meta_prior(0), 1e-300));
      mean_rmse.x.push_back(x), mean_rmse.y.push_back(s->rmse_mean());
      mean_gd.x.push_back(x), mean_gd.y.push_back(std::log10(std::max(s->gd_mean(), 1e-300)));
      for (const auto& t : plan.trials()) {
        if (t.setting() != s->setting()) continue;
        const SweepTrialResult& r = *by_trial.at(t.index());
        const double lg = std::log10(std::max(r.gd(), 1e-300));
        seed_rmse[t.seed()].x.push_back(x), seed_rmse[t.seed()].y.push_back(r.rmse());
        seed_gd[t.seed()].x.push_back(x), seed_gd[t.seed()].y.push_back(lg);
        rmse_lo = std::min(rmse_lo, r.rmse()), rmse_hi = std::max(rmse_hi, r.rmse());
        gd_lo = std::min(gd_lo, lg), gd_hi = std::max(gd_hi, lg);
      }
    }
    int c = 0;
    for (auto& [seed, series] : seed_rmse) {
      series.color = seed_gd[seed].color = kSeedColors[c++ % 5];
      series.label = seed_gd[seed].label = line == 0 ? absl::StrCat("seed ", seed) : "";
      rmse.series.push_back(series);
      gd.series.push_back(seed_gd[seed]);
    }
    rmse.series.push_back(mean_rmse);
    gd.series.push_back(mean_gd);
    ++line;
  }
  const char* const kMarkColors[] = {"#7f7f7f", "#8c564b", "#e377c2", "#17becf"};
  double x_lo = 1e300, x_hi = -1e300;
  for (const SweepSettingSummary& s : sel.settings) {
    x_lo = std::min(x_lo, std::log10(s.meta_prior(0))),
    x_hi = std::max(x_hi, std::log10(s.meta_prior(0)));
  }
  int m = 0;
  for (const auto& mark : plan.config().marks()) {
    const double x = std::log10(mark.meta_prior());
    x_lo = std::min(x_lo, x), x_hi = std::max(x_hi, x);
    experiments::PlotSeries r;
    r.x = {x, x}, r.y = {rmse_lo, rmse_hi};
    r.color = kMarkColors[m++ % 4], r.label = mark.label(), r.dashed = true;
    experiments::PlotSeries g = r;
    g.y = {gd_lo, gd_hi}, g.label.clear();
    rmse.series.push_back(r);
    gd.series.push_back(g);
  }
  // Marks at the grid's ends stay visible off the frame's edge.
  const double pad = 0.05 * std::max(x_hi - x_lo, 1.0);
  rmse.x_lo = gd.x_lo = x_lo - pad;
  rmse.x_hi = gd.x_hi = x_hi + pad;
  for (const SweepSettingSummary& s : sel.settings) {
    if (s.setting() != sel.winner_setting) continue;
    const std::string winner = absl::StrFormat(" (winner: w1 = %g)", s.meta_prior(0));
    rmse.title += winner, gd.title += winner;
  }
  return experiments::RenderSvg({rmse, gd}, 2, 420, 340);
}

}  // namespace

std::string SweepCsv(const SweepPlan& plan, const std::vector<SweepTrialResult>& results,
                     int winner_trial) {
  const auto by_trial = ByTrial(results);
  std::string csv = "trial,setting";
  const int layers = plan.trials(0).meta_prior_size();
  for (int l = 0; l < layers; ++l) absl::StrAppend(&csv, ",w", l + 1);
  absl::StrAppend(&csv,
                  ",w_init,seed,rmse,gd,kld_pq,plans,successes,episodes,"
                  "final_reconstruction,winner\n");
  for (const auto& t : plan.trials()) {
    const SweepTrialResult& r = *by_trial.at(t.index());
    absl::StrAppend(&csv, t.index(), ",", t.setting());
    for (double w : t.meta_prior()) absl::StrAppend(&csv, absl::StrFormat(",%.17g", w));
    absl::StrAppend(
        &csv,
        absl::StrFormat(",%.17g,%d,%.17g,%.17g,%.17g,%d,%d,%d,%.17g,%d\n", t.w_init(), t.seed(),
                        r.rmse(), r.gd(), r.kld_pq(), r.plans(), r.successes(), r.episodes(),
                        r.final_reconstruction(), t.index() == winner_trial ? 1 : 0));
  }
  return csv;
}

absl::Status WriteSweepReport(const std::string& dir, const SweepPlan& plan,
                              const std::vector<SweepTrialResult>& results,
                              const Selection& selection) {
  glean::v1::SweepReport report;
  report.set_id(plan.id());
  report.set_name(plan.name());
  report.set_criterion(selection.criterion);
  *report.mutable_validation_sequences() = plan.validation_sequences();
  report.set_validation_seed(plan.config().validation().seed());
  *report.mutable_trials() = plan.trials();
  std::vector<SweepTrialResult> sorted = results;
  std::sort(sorted.begin(), sorted.end(),
            [](const auto& a, const auto& b) { return a.index() < b.index(); });
  for (const auto& r : sorted) *report.add_results() = r;
  for (const auto& s : selection.settings) *report.add_settings() = s;
  report.set_winner_setting(selection.winner_setting);
  report.set_winner_trial(selection.winner_trial);
  report.set_why(selection.why);
  ASSIGN_OR_RETURN(std::string json, experiments::ReportJson(report));
  RETURN_IF_ERROR(WriteFileAtomically(dir + "/report.json", json));
  RETURN_IF_ERROR(
      WriteFileAtomically(dir + "/report.csv", SweepCsv(plan, sorted, selection.winner_trial)));
  RETURN_IF_ERROR(WriteFileAtomically(dir + "/validation.svg", Svg(plan, sorted, selection)));
  return WriteFileAtomically(dir + "/report.md", Markdown(plan, sorted, selection));
}

}  // namespace glean::sweep
