#include "cli/generate_command.h"

#include <cstdio>

#include "absl/strings/str_cat.h"
#include "base/atomic_file.h"
#include "base/status_macros.h"
#include "experiments/branching_task.h"
#include "models/csv.h"
#include "models/generator.h"
#include "models/io/model_file.h"

namespace glean::cli {

absl::Status RunGenerate(const GenerateCommand& command) {
  models::GenerationRequest request;
  if (command.mode == "prior") {
    request.mode = models::GenerationMode::kPrior;
  } else if (command.mode == "posterior") {
    request.mode = models::GenerationMode::kPosterior;
  } else if (command.mode == "target") {
    request.mode = models::GenerationMode::kTarget;
  } else {
    return absl::InvalidArgumentError(
        absl::StrCat("--mode = '", command.mode, "'; need prior, posterior or target"));
  }
  request.samples = command.samples;
  request.target_sequence = command.sequence;
  request.seed = command.seed;
  GLEAN_ASSIGN_OR_RETURN(models::Model model, models::ReadModelFile(command.model_path));
  GLEAN_ASSIGN_OR_RETURN(
      models::Generation gen,
      models::Generate(model.spec, model.weights, model.a, model.sequences, request));
  const std::string out = command.out_path.empty()
                              ? absl::StrCat("generated_", command.mode, ".csv")
                              : command.out_path;
  GLEAN_RETURN_IF_ERROR(WriteFileAtomically(out, models::SequencesToCsv(gen.trajectories)));
  const auto& dims = model.spec.codec.dims();
  if (dims.size() == 2 && dims[0].name == "x" && dims[1].name == "y") {
    const experiments::GoalSplit split = experiments::CountGoals(gen.trajectories);
    std::printf(
        "%s generation with %s (seed %llu): %d samples, left %.1f %%, right %.1f %%, neither %d; "
        "trajectories in %s\n",
        command.mode.c_str(), model.name.c_str(), static_cast<unsigned long long>(command.seed),
        split.total(), split.left_percent(), split.right_percent(), split.neither, out.c_str());
  } else {
    std::printf("%s generation with %s: %zu trajectories in %s\n", command.mode.c_str(),
                model.name.c_str(), gen.trajectories.size(), out.c_str());
  }
  return absl::OkStatus();
}

}  // namespace glean::cli
