// `glean defaults MODEL`: prints the plan options a model file carries as its defaults, and with
// any of the setting flags writes the file again with those changed (atomically, weights, A and
// provenance untouched): how an operator gives a served model the settings measured best for it.
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "cli/subcommands.h"
#include "models/io/model_file.h"
#include "models/plan.h"

namespace glean::cli {
namespace {

struct DefaultsFlags {
  std::string model_path;
  std::string out;  // empty: model_path
  std::optional<int> iterations, candidates, step_iterations, warm_candidates, warm_iterations;
  std::optional<double> rate;
};

bool AnySet(const DefaultsFlags& f) {
  return f.iterations || f.candidates || f.step_iterations || f.rate || f.warm_candidates ||
         f.warm_iterations;
}

int RunDefaults(const DefaultsFlags& f) {
  absl::StatusOr<models::Model> model = models::ReadModelFile(f.model_path);
  if (!model.ok()) return Report(model.status());
  models::PlanDefaults& d = model->plan_defaults;
  if (AnySet(f)) {
    if (f.iterations) d.iterations = *f.iterations;
    if (f.rate) d.rate = *f.rate;
    if (f.candidates) d.candidates = *f.candidates;
    if (f.step_iterations) d.step_iterations = *f.step_iterations;
    if (f.warm_candidates) d.warm_candidates = *f.warm_candidates;
    if (f.warm_iterations) d.warm_iterations = *f.warm_iterations;
    if (absl::Status s = models::CheckPlanDefaults(d); !s.ok()) return Report(s);
    const std::string out = f.out.empty() ? f.model_path : f.out;
    if (absl::Status s = models::WriteModelFile(out, *model); !s.ok()) return Report(s);
    std::fprintf(stderr, "wrote %s\n", out.c_str());
  }
  std::printf(
      "iterations\t%d\nrate\t%g\ncandidates\t%d\nstep_iterations\t%d\nwarm_candidates\t%d\n"
      "warm_iterations\t%d\n",
      d.iterations, d.rate, d.candidates, d.step_iterations, d.warm_candidates, d.warm_iterations);
  return 0;
}

}  // namespace

Subcommand AddDefaults(CLI::App* parent) {
  auto f = std::make_shared<DefaultsFlags>();
  CLI::App* app = parent->add_subcommand(
      "defaults",
      "Print the plan options a model file carries as its defaults; with a setting flag, write "
      "the file with that default changed (weights untouched)");
  app->add_option("MODEL", f->model_path, "the model file (model.pb)")->required();
  app->add_option("--iterations", f->iterations, "iterations of a plan");
  app->add_option("--rate", f->rate, "the plan adaptation rate");
  app->add_option("--candidates", f->candidates, "candidates of a plan");
  app->add_option("--step_iterations", f->step_iterations,
                  "iterations of every control step after the first in online planning");
  app->add_option("--warm_candidates", f->warm_candidates,
                  "candidates of a warm-started plan (0: --candidates')");
  app->add_option("--warm_iterations", f->warm_iterations,
                  "iterations of a warm-started plan (0: --iterations'); set, the model's "
                  "control sessions start warm unless they say otherwise");
  app->add_option("--out", f->out, "write here instead of over MODEL");
  return {app, [f] { return RunDefaults(*f); }};
}

}  // namespace glean::cli
