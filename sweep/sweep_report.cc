#include "sweep/sweep_report.h"

#include <algorithm>
#include <cmath>
#include <functional>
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

// Refit figures are training ones only: the refit trains on the validation sequences too.
std::string RefitMarkdown(const SweepPlan& plan, const Selection& sel, const SweepTrialResult& r,
                          int64_t epochs) {
  const glean::v1::SweepTrial& t = plan.trials(sel.winner_trial);
  return absl::StrCat(
      "## Refit\n\nTrial ", r.index(), " is the winner's setting (trial ", sel.winner_trial, ": w ",
      Ws(t.meta_prior()), ", w_I ", absl::StrFormat("%g", t.w_init()), ", seed ", t.seed(),
      ") trained again on all ", plan.sequences(), " sequences, the validation ones included, for ",
      epochs, " epochs (the base config's): REC/T ",
      absl::StrFormat("%.4f after %.1f s of training", r.final_reconstruction(), r.train_wall_s()),
      ". It has no validation figures, having trained on those sequences; `--install` installs it "
      "in place of trial ",
      sel.winner_trial, ".\n\n");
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

using TrialFigure = std::function<double(const SweepTrialResult&)>;
using SettingFigure = std::function<double(const SweepSettingSummary&)>;

// One panel of a figure against log10 of layer 1's meta-prior: a thin line per seed, the
// settings' mean thick (one line per group of settings that share everything but w1).
experiments::Plot FigurePanel(const SweepPlan& plan, const std::vector<SweepTrialResult>& results,
                              const Selection& sel, const std::string& name,
                              const TrialFigure& trial_figure,
                              const SettingFigure& setting_figure) {
  const auto by_trial = ByTrial(results);
  std::map<std::string, std::vector<const SweepSettingSummary*>> lines;
  for (const SweepSettingSummary& s : sel.settings) {
    std::string key = absl::StrFormat("w_I %g", s.w_init());
    for (int l = 1; l < s.meta_prior_size(); ++l)
      absl::StrAppend(&key,
                      absl::StrFormat(" w%d/w1 %.6g", l + 1, s.meta_prior(l) / s.meta_prior(0)));
    lines[key].push_back(&s);
  }
  experiments::Plot plot;
  plot.title = "validation " + name, plot.x_label = "log10 w1", plot.y_label = name;
  const char* const kMeanColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd"};
  int line = 0;
  for (const auto& [key, settings] : lines) {
    experiments::PlotSeries mean;
    mean.color = kMeanColors[line % 4];
    mean.width = 2.5;
    mean.label = lines.size() > 1 ? key : "mean over seeds";
    std::map<uint64_t, experiments::PlotSeries> seeds;
    for (const SweepSettingSummary* s : settings) {
      const double x = std::log10(std::max(s->meta_prior(0), 1e-300));
      mean.x.push_back(x), mean.y.push_back(setting_figure(*s));
      for (const auto& t : plan.trials()) {
        if (t.setting() != s->setting()) continue;
        seeds[t.seed()].x.push_back(x);
        seeds[t.seed()].y.push_back(trial_figure(*by_trial.at(t.index())));
      }
    }
    int c = 0;
    for (auto& [seed, series] : seeds) {
      series.color = kSeedColors[c++ % 5];
      if (line == 0) series.label = absl::StrCat("seed ", seed);
      plot.series.push_back(series);
    }
    plot.series.push_back(mean);
    ++line;
  }
  return plot;
}

// The marks as dashed verticals over the panel's data, the x range padded so that marks at the
// grid's ends stay visible, and the winner in the title.
void MarkPanel(const SweepPlan& plan, const Selection& sel, bool legend, experiments::Plot* plot) {
  double y_lo = 1e300, y_hi = -1e300, x_lo = 1e300, x_hi = -1e300;
  for (const auto& series : plot->series) {
    for (double y : series.y) y_lo = std::min(y_lo, y), y_hi = std::max(y_hi, y);
    for (double x : series.x) x_lo = std::min(x_lo, x), x_hi = std::max(x_hi, x);
  }
  const char* const kMarkColors[] = {"#7f7f7f", "#8c564b", "#e377c2", "#17becf"};
  int m = 0;
  for (const auto& mark : plan.config().marks()) {
    const double x = std::log10(mark.meta_prior());
    x_lo = std::min(x_lo, x), x_hi = std::max(x_hi, x);
    experiments::PlotSeries r;
    r.x = {x, x}, r.y = {y_lo, y_hi};
    r.color = kMarkColors[m++ % 4], r.dashed = true;
    if (legend) r.label = mark.label();
    plot->series.push_back(r);
  }
  const double pad = 0.05 * std::max(x_hi - x_lo, 1.0);
  plot->x_lo = x_lo - pad, plot->x_hi = x_hi + pad;
  for (const SweepSettingSummary& s : sel.settings) {
    if (s.setting() == sel.winner_setting) {
      plot->title += absl::StrFormat(" (winner: w1 = %g)", s.meta_prior(0));
    }
  }
}

// Validation RMSE, log10 GD and, scored in glean-sim, success against log10 w1.
std::string Svg(const SweepPlan& plan, const std::vector<SweepTrialResult>& results,
                const Selection& sel) {
  auto log_gd = [](double gd) { return std::log10(std::max(gd, 1e-300)); };
  std::vector<experiments::Plot> plots = {
      FigurePanel(
          plan, results, sel, "RMSE", [](const SweepTrialResult& r) { return r.rmse(); },
          [](const SweepSettingSummary& s) { return s.rmse_mean(); }),
      FigurePanel(
          plan, results, sel, "log10 GD", [&](const SweepTrialResult& r) { return log_gd(r.gd()); },
          [&](const SweepSettingSummary& s) { return log_gd(s.gd_mean()); })};
  if (Simulated(plan)) {
    plots.push_back(FigurePanel(
        plan, results, sel, "success %",
        [](const SweepTrialResult& r) {
          return r.episodes() > 0 ? 100.0 * r.successes() / r.episodes() : 0.0;
        },
        [](const SweepSettingSummary& s) { return 100 * s.success_rate(); }));
  }
  for (size_t i = 0; i < plots.size(); ++i) MarkPanel(plan, sel, i == 0, &plots[i]);
  return experiments::RenderSvg(plots, static_cast<int>(plots.size()), 420, 340);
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
                              const Selection& selection, const SweepTrialResult* refit) {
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
  std::string md = Markdown(plan, sorted, selection);
  if (refit != nullptr) {
    glean::v1::TrainConfig base;
    GLEAN_RETURN_IF_ERROR(models::ParseTextProto(plan.base_config_text(), "base config", &base));
    *report.mutable_refit() = *refit;
    report.set_refit_epochs(base.epochs());
    md = absl::StrCat(md, "\n", RefitMarkdown(plan, selection, *refit, base.epochs()));
  }
  GLEAN_ASSIGN_OR_RETURN(std::string json, experiments::ReportJson(report));
  GLEAN_RETURN_IF_ERROR(WriteFileAtomically(dir + "/report.json", json));
  GLEAN_RETURN_IF_ERROR(
      WriteFileAtomically(dir + "/report.csv", SweepCsv(plan, sorted, selection.winner_trial)));
  GLEAN_RETURN_IF_ERROR(WriteFileAtomically(dir + "/validation.svg", Svg(plan, sorted, selection)));
  return WriteFileAtomically(dir + "/report.md", md);
}

}  // namespace glean::sweep
