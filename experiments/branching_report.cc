#include "experiments/branching_report.h"

#include <cstdio>
#include <optional>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "base/atomic_file.h"
#include "base/status_macros.h"
#include "experiments/paper_values.h"
#include "experiments/report_json.h"
#include "experiments/svg_plot.h"
#include "glean/v1/report.pb.h"
#include "models/dataset.h"

namespace glean::experiments {
namespace {

using models::Trajectory;

const char* kColors[] = {"#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e"};

Plot XyPlot(const std::string& title, const std::vector<Trajectory>& ts, const std::string& color,
            double opacity) {
  Plot p;
  p.title = title;
  p.x_label = "x";
  p.y_label = "y";
  p.x_lo = 0, p.x_hi = 1, p.y_lo = 0, p.y_hi = 1;
  p.rects = {{0.0, 0.5, 0.5, 1.0, "#f2e6e6"}, {0.5, 0.0, 1.0, 0.5, "#e6ecf2"}};
  for (const Trajectory& t : ts) {
    PlotSeries s;
    s.color = color;
    s.opacity = opacity;
    for (int k = 0; k < t.rows(); ++k) s.x.push_back(t(k, 0)), s.y.push_back(t(k, 1));
    p.series.push_back(std::move(s));
  }
  return p;
}

Plot OverTime(const std::string& title, const std::vector<Trajectory>& ts, int dim,
              const std::string& color, double opacity) {
  Plot p;
  p.title = title;
  p.x_label = "t";
  p.y_label = dim == 0 ? "x" : "y";
  p.y_lo = 0, p.y_hi = 1;
  for (const Trajectory& t : ts) {
    PlotSeries s;
    s.color = color;
    s.opacity = opacity;
    for (int k = 0; k < t.rows(); ++k) s.x.push_back(k + 1), s.y.push_back(t(k, dim));
    p.series.push_back(std::move(s));
  }
  return p;
}

std::string Sci(double v) { return absl::StrFormat("%.2e", v); }

// The paper's Table plan1 cells for a setting, "-" where it has none.
std::string PaperPlan(MetaPriorSetting setting) {
  const std::optional<PaperPlanRow> row = PaperBranchingPlan(setting);
  return row.has_value() ? PlanCells(row) : "-";
}

// results.json: every figure per run, per model.
v1::BranchingResults ResultsMessage(const BranchingExperiment& ex,
                                    const std::vector<ModelResults>& results) {
  v1::BranchingResults out;
  out.set_experiment("branching");
  out.set_runs(ex.runs);
  out.set_test_dir(ex.test_dir);
  auto put = [](const std::vector<double>& from, google::protobuf::RepeatedField<double>* to) {
    to->Add(from.begin(), from.end());
  };
  for (const ModelResults& r : results) {
    v1::BranchingResults::Model* m = out.add_models();
    m->set_name(r.name);
    m->set_path(r.path);
    m->set_epochs(static_cast<int32_t>(r.epochs));
    m->set_train_seed(r.train_seed);
    m->set_dataset_digest(r.digest);
    m->set_run_seeds(absl::StrCat("0..", ex.runs - 1));
    put(r.prior_left, m->mutable_prior_left_percent());
    put(r.prior_right, m->mutable_prior_right_percent());
    put(r.target_left, m->mutable_target_left_percent());
    put(r.target_right, m->mutable_target_right_percent());
    put(r.rmse, m->mutable_rmse());
    put(r.gd_raw, m->mutable_gd_raw());
    put(r.gd_decoded, m->mutable_gd_decoded());
    put(r.kld_sum, m->mutable_kld_pq_sum());
    put(r.kld_mean, m->mutable_kld_pq_per_step());
    put(r.center_rmse, m->mutable_center_rmse());
    put(r.center_gd, m->mutable_center_gd());
  }
  return out;
}

// tables.md and tables.csv: ours beside the paper's.
void WriteTables(const BranchingExperiment& ex, const std::vector<ModelResults>& results,
                 size_t tests, size_t centers, std::string* md_out, std::string* csv_out) {
  std::string md, csv = "table,model,metric,mean,sd\n";
  // A table of the left / right goal split per model, beside the paper's.
  auto split_table = [&](const std::string& heading, const std::string& tag,
                         std::optional<PaperSplit> (*paper)(MetaPriorSetting),
                         std::vector<double> ModelResults::*left,
                         std::vector<double> ModelResults::*right) {
    absl::StrAppendFormat(&md,
                          "%s\n\n| model | left %% (mean +- sd over %d runs) | right %% | paper "
                          "left / right %% |\n|---|---|---|---|\n",
                          heading, ex.runs);
    for (const ModelResults& r : results) {
      const MeanSd l = Stats(r.*left), rt = Stats(r.*right);
      absl::StrAppendFormat(&md, "| %s | %.1f +- %.1f | %.1f +- %.1f | %s |\n", r.name, l.mean,
                            l.sd, rt.mean, rt.sd, SplitCell(paper(r.setting)));
      absl::StrAppendFormat(&csv, "%s,%s,left_percent,%.4f,%.4f\n%s,%s,right_percent,%.4f,%.4f\n",
                            tag, r.name, l.mean, l.sd, tag, r.name, rt.mean, rt.sd);
    }
  };
  split_table("## Prior generation: % of 60 samples in the left / right goal area (Table unddist)",
              "unddist", PaperPriorSplit, &ModelResults::prior_left, &ModelResults::prior_right);
  split_table(absl::StrFormat("\n## Target regeneration from training sequence %d: %% left / right "
                              "(Table tgtdist)",
                              ex.target_sequence),
              "tgtdist", PaperTargetSplit, &ModelResults::target_left, &ModelResults::target_right);
  absl::StrAppendFormat(&md,
                        "\n## Plan generation on %zu test sequences, %d runs (Table plan1)\n\n"
                        "| model | KLD_pq sum over steps | KLD_pq per step | RMSE +- sd | GD (raw) "
                        "+- sd | GD (decoded GT) +- sd | paper: KLD_pq, RMSE, GD |\n"
                        "|---|---|---|---|---|---|---|\n",
                        tests, ex.runs);
  for (const ModelResults& r : results) {
    const MeanSd ks = Stats(r.kld_sum), km = Stats(r.kld_mean), rm = Stats(r.rmse),
                 gr = Stats(r.gd_raw), gd = Stats(r.gd_decoded);
    absl::StrAppendFormat(&md, "| %s | %.2f | %.3f | %.4f +- %.4f | %s +- %s | %s +- %s | %s |\n",
                          r.name, ks.mean, km.mean, rm.mean, rm.sd, Sci(gr.mean), Sci(gr.sd),
                          Sci(gd.mean), Sci(gd.sd), PaperPlan(r.setting));
    for (const auto& [metric, s] :
         std::vector<std::pair<std::string, MeanSd>>{{"kld_pq_sum", ks},
                                                     {"kld_pq_per_step", km},
                                                     {"rmse", rm},
                                                     {"gd_raw", gr},
                                                     {"gd_decoded", gd}}) {
      absl::StrAppendFormat(&csv, "plan1,%s,%s,%.6g,%.6g\n", r.name, metric, s.mean, s.sd);
    }
  }
  if (centers != 0) {
    absl::StrAppendFormat(
        &md,
        "\n## Centre goals (untrained region), %zu sequences, %d runs (Fig. center1)\n\n"
        "| model | RMSE to the straight ground truth | GD (raw) |\n|---|---|---|\n",
        centers, ex.runs);
    for (const ModelResults& r : results) {
      const MeanSd rm = Stats(r.center_rmse), g = Stats(r.center_gd);
      absl::StrAppendFormat(&md, "| %s | %.4f +- %.4f | %s +- %s |\n", r.name, rm.mean, rm.sd,
                            Sci(g.mean), Sci(g.sd));
      absl::StrAppendFormat(&csv, "center1,%s,rmse,%.6g,%.6g\ncenter1,%s,gd_raw,%.6g,%.6g\n",
                            r.name, rm.mean, rm.sd, r.name, g.mean, g.sd);
    }
  }
  md +=
      "\nRMSE: per plan over all steps and dims, averaged over the test sequences; sd over runs. "
      "GD: squared "
      "Euclidean error at the last step. KLD_pq: unweighted KL(q||p) summed over z units and "
      "layers.\n";

  *md_out = std::move(md);
  *csv_out = std::move(csv);
}

// The SVG plots: prior generation, target regeneration, the plans, the KLD over time, and the
// training data when given.
absl::Status WritePlots(const BranchingExperiment& ex, const models::NetworkSpec& spec,
                        const std::vector<ModelResults>& results,
                        const std::vector<Trajectory>& tests,
                        const std::vector<Trajectory>& centers) {
  std::vector<Plot> prior, target, plans, plans_x, center, kld;
  for (size_t i = 0; i < results.size(); ++i) {
    const ModelResults& r = results[i];
    prior.push_back(XyPlot("prior generation: " + r.name, r.prior_plot, kColors[i % 5], 0.5));
    target.push_back(XyPlot("target regeneration: " + r.name, r.target_plot, kColors[i % 5], 0.5));
    plans.push_back(XyPlot("plans: " + r.name, r.plans, kColors[i % 5], 0.8));
    plans_x.push_back(OverTime("plans, x over time: " + r.name, r.plans, 0, kColors[i % 5], 0.8));
    if (!centers.empty())
      center.push_back(XyPlot("centre-goal plans: " + r.name, r.center_plans, kColors[i % 5], 0.8));
  }
  plans.insert(plans.begin(), XyPlot("test sequences (ground truth)", tests, "#555555", 0.8));
  plans_x.insert(plans_x.begin(), OverTime("ground truth, x over time", tests, 0, "#555555", 0.8));
  if (!centers.empty())
    center.insert(center.begin(), XyPlot("centre goals (ground truth)", centers, "#555555", 0.8));
  for (int l = 0; l < spec.num_layers(); ++l) {
    Plot p;
    p.title = absl::StrCat("KLD during target regeneration, layer ", l + 1);
    p.x_label = "t";
    p.y_label = "KL(q||p)";
    for (size_t i = 0; i < results.size(); ++i) {
      const ModelResults& r = results[i];
      PlotSeries s;
      PlotBand b;
      s.color = b.color = kColors[i % 5];
      s.width = 2;
      s.label = r.name;
      for (int k = 0; k < r.target_kld_mean.rows(); ++k) {
        s.x.push_back(k + 1), s.y.push_back(r.target_kld_mean(k, l));
        b.x.push_back(k + 1), b.lo.push_back(r.target_kld_mean(k, l) - r.target_kld_sd(k, l));
        b.hi.push_back(r.target_kld_mean(k, l) + r.target_kld_sd(k, l));
      }
      p.series.push_back(s);
      p.bands.push_back(b);
    }
    kld.push_back(std::move(p));
  }
  if (!ex.train_data.empty()) {
    GLEAN_ASSIGN_OR_RETURN(models::Dataset train,
                           models::LoadDataset(ex.train_data, spec.codec, spec.timesteps));
    std::vector<Plot> data = {XyPlot("training data", train.raw, "#555555", 0.5),
                              OverTime("training data: x", train.raw, 0, "#555555", 0.5),
                              OverTime("training data: y", train.raw, 1, "#555555", 0.5)};
    GLEAN_RETURN_IF_ERROR(
        WriteFileAtomically(ex.out_dir + "/training_data.svg", RenderSvg(data, 3)));
  }
  GLEAN_RETURN_IF_ERROR(
      WriteFileAtomically(ex.out_dir + "/prior_generation.svg", RenderSvg(prior, 3)));
  GLEAN_RETURN_IF_ERROR(
      WriteFileAtomically(ex.out_dir + "/target_regeneration.svg", RenderSvg(target, 3)));
  GLEAN_RETURN_IF_ERROR(WriteFileAtomically(ex.out_dir + "/plans_xy.svg", RenderSvg(plans, 4)));
  GLEAN_RETURN_IF_ERROR(WriteFileAtomically(ex.out_dir + "/plans_x.svg", RenderSvg(plans_x, 4)));
  GLEAN_RETURN_IF_ERROR(
      WriteFileAtomically(ex.out_dir + "/target_kld.svg", RenderSvg(kld, 2, 480, 320)));
  if (!center.empty())
    GLEAN_RETURN_IF_ERROR(
        WriteFileAtomically(ex.out_dir + "/center_plans.svg", RenderSvg(center, 4)));
  return absl::OkStatus();
}

}  // namespace

absl::Status WriteBranchingReport(const BranchingExperiment& ex, const models::NetworkSpec& spec,
                                  const std::vector<ModelResults>& results,
                                  const std::vector<Trajectory>& tests,
                                  const std::vector<Trajectory>& centers) {
  std::string md, csv;
  WriteTables(ex, results, tests.size(), centers.size(), &md, &csv);
  GLEAN_ASSIGN_OR_RETURN(const std::string json, ReportJson(ResultsMessage(ex, results)));
  GLEAN_RETURN_IF_ERROR(WriteFileAtomically(ex.out_dir + "/tables.md", md));
  GLEAN_RETURN_IF_ERROR(WriteFileAtomically(ex.out_dir + "/tables.csv", csv));
  GLEAN_RETURN_IF_ERROR(WriteFileAtomically(ex.out_dir + "/results.json", json));

  GLEAN_RETURN_IF_ERROR(WritePlots(ex, spec, results, tests, centers));
  std::printf("%s\nwritten to %s: tables.md, tables.csv, results.json, *.svg\n", md.c_str(),
              ex.out_dir.c_str());
  return absl::OkStatus();
}

}  // namespace glean::experiments
