#include "sweep/install.h"

#include <dirent.h>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "base/atomic_file.h"
#include "base/status_macros.h"
#include "models/io/model_file.h"
#include "models/io/text_proto.h"
#include "sweep/sweep_directory.h"
#include "sweep/sweep_grid.h"
#include "train/train_outputs.h"

namespace glean::sweep {
namespace {

int64_t NextVersion(const std::string& model_dir) {
  int64_t highest = 0;
  if (DIR* d = ::opendir(model_dir.c_str())) {
    while (dirent* e = ::readdir(d)) {
      int64_t v;
      if (absl::SimpleAtoi(e->d_name, &v) && v > highest) highest = v;
    }
    ::closedir(d);
  }
  return highest + 1;
}

}  // namespace

absl::Status CheckInstallTarget(const std::string& target) {
  const size_t slash = target.rfind('/');
  if (slash != std::string::npos && slash > 0 && IsPlainName(target.substr(slash + 1))) {
    return absl::OkStatus();
  }
  return absl::InvalidArgumentError(absl::StrCat(
      "--install = '", target, "'; need REPO/NAME, NAME of letters, digits, '_' and '-'"));
}

absl::StatusOr<std::string> InstallWinner(const std::string& dir, const glean::v1::SweepPlan& plan,
                                          const Selection& selection, const std::string& target,
                                          bool refit) {
  GLEAN_RETURN_IF_ERROR(CheckInstallTarget(target));
  const size_t slash = target.rfind('/');
  const std::string repo = target.substr(0, slash), name = target.substr(slash + 1);
  const int index = refit ? RefitIndex(plan) : selection.winner_trial;
  GLEAN_ASSIGN_OR_RETURN(models::Model model,
                         models::ReadModelFile(train::ModelPath(TrialTrainDir(dir, index))));
  GLEAN_ASSIGN_OR_RETURN(std::string config_text, ReadFile(TrialConfigPath(dir, index)));
  glean::v1::TrainConfig base;
  GLEAN_RETURN_IF_ERROR(models::ParseTextProto(plan.base_config_text(), "base config", &base));
  model.name = name;
  model.provenance.sweep = {
      plan.id(),           selection.winner_trial, GridInWords(plan.config(), base),
      selection.criterion, selection.why,          refit};
  const std::string version_dir =
      absl::StrCat(repo, "/", name, "/", NextVersion(repo + "/" + name));
  GLEAN_RETURN_IF_ERROR(MakeDirectories(version_dir));
  // The config's train_data names the sweep's own data, relative to the trial's directory.
  const int sequences =
      refit ? plan.sequences() : plan.sequences() - plan.validation_sequences_size();
  GLEAN_RETURN_IF_ERROR(WriteFileAtomically(
      version_dir + "/config.textproto",
      absl::StrCat("# Installed by glean sweep: sweep ", plan.id(), ", trial ", index,
                   refit ? absl::StrCat(" (the refit of trial ", selection.winner_trial, ")") : "",
                   ". train_data is the sweep's ", refit ? "data" : "training split", " (",
                   sequences, " of the ", plan.sequences(),
                   " sequences), relative to the trial's directory.\n", config_text)));
  const std::string path = version_dir + "/model.pb";
  GLEAN_RETURN_IF_ERROR(models::WriteModelFile(path, model));
  return path;
}

}  // namespace glean::sweep
