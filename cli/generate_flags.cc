// `glean generate`: its flags and run.
#include <memory>

#include "cli/generate_command.h"
#include "cli/subcommands.h"
#include "flags/flag_types.h"

namespace glean::cli {

Subcommand AddGenerate(CLI::App* parent) {
  auto c = std::make_shared<GenerateCommand>();
  CLI::App* app = parent->add_subcommand(
      "generate", "Prior generation, posterior or target regeneration with a trained model");
  app->add_option("--model", c->model_path, "the model file")->required();
  app->add_option("--mode", c->mode, "prior, posterior or target")->capture_default_str();
  app->add_option("--sequence", c->sequence,
                  "--mode target: the trained sequence whose A_1 starts every sample")
      ->capture_default_str();
  app->add_option("--samples", c->samples, "number of samples (prior and target modes)")
      ->capture_default_str();
  app->add_option("--seed", c->seed, "noise seed")
      ->check(flags::NotNegative())
      ->capture_default_str();
  app->add_option("--out", c->out_path, "the CSV to write (default: generated_<mode>.csv)");
  return {app, [c] { return Report(RunGenerate(*c)); }};
}

}  // namespace glean::cli
