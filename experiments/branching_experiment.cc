#include "experiments/branching_experiment.h"

#include <dirent.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "base/atomic_file.h"
#include "base/progress_line.h"
#include "base/status_macros.h"
#include "experiments/branching_report.h"
#include "experiments/branching_results.h"
#include "experiments/branching_task.h"
#include "models/dataset.h"
#include "models/generator.h"
#include "models/io/model_file.h"
#include "models/plan.h"
#include "models/plan_options_request.h"

namespace glean::experiments {
namespace {

using models::Trajectory;

absl::StatusOr<std::vector<std::string>> CsvFiles(const std::string& dir) {
  DIR* d = ::opendir(dir.c_str());
  if (d == nullptr) return absl::NotFoundError(absl::StrCat("cannot open directory '", dir, "'"));
  std::vector<std::string> files;
  while (dirent* e = ::readdir(d)) {
    if (absl::EndsWith(e->d_name, ".csv")) files.push_back(absl::StrCat(dir, "/", e->d_name));
  }
  ::closedir(d);
  // Natural order: path_..._2_ before path_..._10_.
  std::sort(files.begin(), files.end(), [](const std::string& a, const std::string& b) {
    return a.size() != b.size() ? a.size() < b.size() : a < b;
  });
  if (files.empty()) return absl::NotFoundError(absl::StrCat("no .csv sequences in '", dir, "'"));
  return files;
}

absl::StatusOr<std::vector<Trajectory>> LoadSequences(const std::vector<std::string>& files,
                                                      const models::Model& model) {
  std::vector<Trajectory> out;
  for (const std::string& f : files) {
    GLEAN_ASSIGN_OR_RETURN(models::Dataset d,
                           models::LoadDataset(f, model.spec.codec, model.spec.timesteps));
    for (auto& t : d.raw) out.push_back(std::move(t));
  }
  return out;
}

double Rmse(const Trajectory& a, const Trajectory& b) {
  return std::sqrt((a - b).array().square().mean());
}

double LastStepSquaredError(const Trajectory& a, const Trajectory& b) {
  return (a.row(a.rows() - 1) - b.row(b.rows() - 1)).squaredNorm();
}

// Prior generation and target regeneration, 60 samples each with seed `run`: the goal splits,
// and for run 0 the trajectories and the KLD per step of the target regeneration.
absl::Status GenerationRun(const models::Model& model, const BranchingExperiment& ex, int run,
                           ModelResults* result, const std::function<void()>& tick) {
  ModelResults& r = *result;
  for (const auto mode : {models::GenerationMode::kPrior, models::GenerationMode::kTarget}) {
    models::GenerationRequest req;
    req.mode = mode;
    req.samples = 60;
    req.target_sequence = ex.target_sequence;
    req.seed = run;
    GLEAN_ASSIGN_OR_RETURN(models::Generation gen, models::Generate(model.spec, model.weights,
                                                                    model.a, model.sequences, req));
    const GoalSplit split = CountGoals(gen.trajectories);
    const bool prior = mode == models::GenerationMode::kPrior;
    (prior ? r.prior_left : r.target_left).push_back(split.left_percent());
    (prior ? r.prior_right : r.target_right).push_back(split.right_percent());
    if (run == 0) {
      (prior ? r.prior_plot : r.target_plot) = gen.trajectories;
      if (!prior) {
        const int T = model.spec.timesteps, L = model.spec.num_layers(), B = req.samples;
        r.target_kld_mean.setZero(T, L);
        r.target_kld_sd.setZero(T, L);
        for (int k = 0; k < T; ++k) {
          for (int l = 0; l < L; ++l) {
            std::vector<double> v;
            v.reserve(B);
            for (int n = 0; n < B; ++n) v.push_back(gen.kl(k * B + n, l));
            const MeanSd s = Stats(v);
            r.target_kld_mean(k, l) = s.mean, r.target_kld_sd(k, l) = s.sd;
          }
        }
      }
    }
    tick();
  }
  return absl::OkStatus();
}

// Plans with seed `run` for every test and centre sequence, from its first frame to its last,
// with the model's default options: the per-run means, and for run 0 the plans.
absl::Status PlanRun(const models::Model& model, const BranchingExperiment& ex, int run,
                     const std::vector<Trajectory>& tests, const std::vector<Trajectory>& centers,
                     ModelResults* result, const std::function<void()>& tick) {
  ModelResults& r = *result;
  models::PlanOptionsRequest request;
  request.iterations = ex.iterations;
  request.candidates = ex.candidates;
  request.seed = run;
  request.warm_start = ex.warm_start;
  request.stop_window = ex.stop_window;
  GLEAN_ASSIGN_OR_RETURN(models::PlanOptions o,
                         models::ResolvePlanOptions(model, request, models::PlanLimits()));
  o.threads = ex.threads;
  auto plan_for = [&](const Trajectory& truth) {
    return models::Plan(model, truth.row(0).transpose(), truth.row(truth.rows() - 1).transpose(),
                        o);
  };
  double rmse = 0, gd_raw = 0, gd_dec = 0, kld_sum = 0, kld_mean = 0;
  for (const Trajectory& truth : tests) {
    GLEAN_ASSIGN_OR_RETURN(models::PlanResult plan, plan_for(truth));
    // The ground truth decoded the way plans are: encoded, then the expectation.
    GLEAN_ASSIGN_OR_RETURN(models::MatR<double> enc, model.spec.codec.Encode(truth));
    const Trajectory truth_decoded = model.spec.codec.DecodeExpectation(enc);
    rmse += Rmse(plan.plan, truth);
    gd_raw += LastStepSquaredError(plan.plan, truth);
    gd_dec += LastStepSquaredError(plan.plan, truth_decoded);
    kld_sum += plan.kld_sum;
    kld_mean += plan.kld_mean;
    if (run == 0) r.plans.push_back(plan.plan);
    tick();
  }
  const double n = tests.size();
  r.rmse.push_back(rmse / n), r.gd_raw.push_back(gd_raw / n), r.gd_decoded.push_back(gd_dec / n);
  r.kld_sum.push_back(kld_sum / n), r.kld_mean.push_back(kld_mean / n);
  for (const Trajectory& truth : centers) {
    GLEAN_ASSIGN_OR_RETURN(models::PlanResult plan, plan_for(truth));
    r.center_rmse.push_back(Rmse(plan.plan, truth));
    r.center_gd.push_back(LastStepSquaredError(plan.plan, truth));
    if (run == 0) r.center_plans.push_back(plan.plan);
    tick();
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status RunBranchingExperiment(const BranchingExperiment& ex) {
  if (ex.model_paths.empty()) return absl::InvalidArgumentError("--models: no model given");
  if (ex.runs < 1 || ex.runs > 1000)
    return absl::InvalidArgumentError(absl::StrCat("--runs = ", ex.runs, "; need 1..1000"));
  GLEAN_RETURN_IF_ERROR(MakeDirectories(ex.out_dir));
  GLEAN_ASSIGN_OR_RETURN(std::vector<std::string> test_files, CsvFiles(ex.test_dir));
  std::vector<std::string> center_files;
  if (!ex.center_dir.empty()) {
    GLEAN_ASSIGN_OR_RETURN(center_files, CsvFiles(ex.center_dir));
  }
  std::vector<models::Model> models;
  for (const std::string& path : ex.model_paths) {
    GLEAN_ASSIGN_OR_RETURN(models::Model m, models::ReadModelFile(path));
    const auto& dims = m.spec.codec.dims();
    if (dims.size() != 2 || dims[0].name != "x" || dims[1].name != "y") {
      return absl::InvalidArgumentError(absl::StrCat(path, ": not a 2D model (dims x, y)"));
    }
    models.push_back(std::move(m));
  }
  GLEAN_ASSIGN_OR_RETURN(std::vector<Trajectory> tests, LoadSequences(test_files, models[0]));
  std::vector<Trajectory> centers;
  if (!center_files.empty()) {
    GLEAN_ASSIGN_OR_RETURN(centers, LoadSequences(center_files, models[0]));
  }

  const int64_t total =
      static_cast<int64_t>(models.size()) * ex.runs * (tests.size() + centers.size() + 2);
  ProgressLine progress(0, total, "task");
  int64_t done = 0;
  std::vector<ModelResults> results;
  for (size_t mi = 0; mi < models.size(); ++mi) {
    const models::Model& model = models[mi];
    ModelResults r;
    r.name = model.name;
    r.path = ex.model_paths[mi];
    std::vector<double> meta_prior;
    for (const models::LayerSpec& l : model.spec.layers) meta_prior.push_back(l.w);
    r.setting = BranchingSetting(meta_prior);
    r.epochs = model.provenance.epochs;
    r.train_seed = model.provenance.seed;
    r.digest = model.provenance.dataset_digest;
    auto tick = [&] { progress.Update(++done, r.name); };
    for (int run = 0; run < ex.runs; ++run) {
      GLEAN_RETURN_IF_ERROR(GenerationRun(model, ex, run, &r, tick));
      GLEAN_RETURN_IF_ERROR(PlanRun(model, ex, run, tests, centers, &r, tick));
    }
    results.push_back(std::move(r));
  }
  progress.Finish();
  return WriteBranchingReport(ex, models[0].spec, results, tests, centers);
}

}  // namespace glean::experiments
