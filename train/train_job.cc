#include "train/train_job.h"

#include <atomic>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/time/clock.h"
#include "base/atomic_file.h"
#include "base/progress_line.h"
#include "base/status_macros.h"
#include "models/dataset.h"
#include "models/io/model_file.h"
#include "models/io/train_config.h"
#include "models/training.h"
#include "train/train_outputs.h"

namespace glean::train {
namespace {

std::string LossText(const models::EpochLoss& loss) {
  std::vector<std::string> kld;
  for (double k : loss.complexity) kld.push_back(absl::StrFormat("%.5f", k));
  return absl::StrFormat("rec %.5f  kld [%s]", loss.reconstruction, absl::StrJoin(kld, " "));
}

}  // namespace

// A little over 80 lines, kept whole so that the order of the checkpoint writes and the two stop
// checks (inside an epoch, between epochs) reads in one place.
absl::Status RunTrainJob(const TrainJob& job) {
  GLEAN_ASSIGN_OR_RETURN(models::TrainConfig config, models::ReadTrainConfig(job.config_path));
  config.options.threads = job.threads;
  GLEAN_ASSIGN_OR_RETURN(
      models::Dataset data,
      models::LoadDataset(config.train_data, config.spec.codec, config.spec.timesteps));
  GLEAN_RETURN_IF_ERROR(MakeDirectories(job.out_dir));
  const std::string checkpoint_path = CheckpointPath(job.out_dir);
  // A run killed mid-write leaves its temporaries; this run is the directory's one writer.
  for (const std::string& file : {checkpoint_path, ModelPath(job.out_dir), ConfigPath(job.out_dir)})
    GLEAN_RETURN_IF_ERROR(RemoveStaleTemporaries(file).status());

  models::TrainingState state;
  double previous_wall_s = 0;
  if (job.resume) {
    GLEAN_ASSIGN_OR_RETURN(models::Checkpoint checkpoint,
                           ReadResumableCheckpoint(checkpoint_path, job.config_path, config, data));
    state = std::move(checkpoint.state);
    previous_wall_s = checkpoint.model.provenance.wall_time_s;
    std::fprintf(stderr, "resuming %s at epoch %lld\n", config.name.c_str(),
                 static_cast<long long>(state.epoch));
  } else {
    state = models::InitialStateFor(config.kind, config.spec, static_cast<int>(data.encoded.size()),
                                    config.options);
  }
  GLEAN_ASSIGN_OR_RETURN(
      auto trainer, models::CreateTrainer(config.kind, config.spec, config.options, data.encoded,
                                          std::move(state)));

  const absl::Time start = absl::Now();
  auto wall = [&] { return previous_wall_s + absl::ToDoubleSeconds(absl::Now() - start); };

  // The epoch of the checkpoint on disk (-1: none yet), so that a stop inside an epoch writes one
  // only when the file does not already hold the state it keeps.
  int64_t saved_epoch = job.resume ? trainer->state().epoch : -1;
  auto save_checkpoint = [&](const models::EpochLoss& loss) {
    const models::Model m = TrainedModel(config, data, trainer->state(), loss, wall());
    GLEAN_RETURN_IF_ERROR(
        WriteFileAtomically(checkpoint_path, models::SerializeCheckpoint(m, trainer->state())));
    saved_epoch = trainer->state().epoch;
    return absl::OkStatus();
  };
  const std::atomic<bool> never(false);
  const std::atomic<bool>& stop_signal =
      job.stop_requested != nullptr ? *job.stop_requested : never;

  ProgressLine progress(trainer->state().epoch, config.epochs, "epoch");
  models::EpochLoss loss;
  while (trainer->state().epoch < config.epochs) {
    std::optional<models::EpochLoss> ran = trainer->RunEpochUnlessStopped(stop_signal);
    if (!ran.has_value()) {
      // The interrupted epoch left the state as the last one ended: that is what is kept.
      const int64_t kept = trainer->state().epoch;
      if (saved_epoch != kept) GLEAN_RETURN_IF_ERROR(save_checkpoint(loss));
      progress.Finish();
      return absl::CancelledError(absl::StrCat(
          "stopped during epoch ", kept + 1, ", which is not saved; checkpoint of epoch ", kept,
          " in ", checkpoint_path, "; continue with --resume"));
    }
    loss = *std::move(ran);
    if (!std::isfinite(loss.total())) {
      return absl::InternalError(
          absl::StrCat("loss is ", loss.total(), " at epoch ", loss.epoch,
                       "; training stopped (the checkpoint before it is kept)"));
    }
    const int64_t epoch = trainer->state().epoch;
    if (epoch % config.progress_interval == 0 || epoch == config.epochs)
      progress.Update(epoch, LossText(loss));
    const bool stop =
        stop_signal.load() || (job.stop_after_epoch > 0 && epoch >= job.stop_after_epoch);
    if ((config.checkpoint_interval > 0 && epoch % config.checkpoint_interval == 0) || stop) {
      GLEAN_RETURN_IF_ERROR(save_checkpoint(loss));
    }
    if (stop && epoch < config.epochs) {
      progress.Finish();
      return absl::CancelledError(absl::StrCat("stopped at epoch ", epoch, "; checkpoint in ",
                                               checkpoint_path, "; continue with --resume"));
    }
  }
  progress.Finish();
  const models::EpochLoss final_loss = trainer->Evaluate();
  const models::Model model = TrainedModel(config, data, trainer->state(), final_loss, wall());
  GLEAN_RETURN_IF_ERROR(save_checkpoint(final_loss));
  GLEAN_RETURN_IF_ERROR(models::WriteModelFile(ModelPath(job.out_dir), model));
  GLEAN_RETURN_IF_ERROR(WriteFileAtomically(ConfigPath(job.out_dir), config.text));
  std::fprintf(stderr, "trained %s: %lld epochs in %.1f s; final (no dropout) %s\n",
               config.name.c_str(), static_cast<long long>(trainer->state().epoch), wall(),
               LossText(final_loss).c_str());
  return absl::OkStatus();
}

}  // namespace glean::train
