// A sweep's directory: the plan every trial runner reads, the validation split and each trial's
// training config.
//
//   DIR/plan.textproto               the SweepPlan (written last: its presence means laid out)
//   DIR/sweep.textproto              the sweep config as given; DIR/base_config.textproto
//   DIR/data/train.npy               the training sequences minus the held-out ones (encoded)
//   DIR/data/validation.csv          the held-out sequences, raw; validation_scenes.csv beside
//                                    them when the training data has a <stem>_scenes.csv
//   DIR/trials/<i>/config.textproto  trial i's training config; train/ its `glean train` output;
//                                    result.textproto its validation figures; log.txt
//   DIR/trials/<n>/                  with --refit, n the number of trials: the winner's setting
//                                    trained again on DIR/data/all.npy (every sequence) for the
//                                    base config's epochs; result.textproto its training figures
#ifndef GLEAN_SWEEP_SWEEP_DIRECTORY_H_
#define GLEAN_SWEEP_SWEEP_DIRECTORY_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "glean/v1/sweep.pb.h"

namespace glean::sweep {

struct SweepRequest {
  std::string config_path;  // the sweep config (protobuf text)
  std::string out_dir;
  std::string sim_address;  // glean-sim for 17-dim models; empty: not scored in it
  bool resume = false;      // out_dir may hold this same sweep
};

// Reads and checks the sweep config and its base config, splits the training data and lays out
// out_dir. A directory that holds a sweep already is refused unless `resume` is set and it holds
// this same sweep (the same id). Errors name the file, the field and the value.
absl::StatusOr<glean::v1::SweepPlan> PrepareSweep(const SweepRequest& request);

// DIR/plan.textproto as written by PrepareSweep.
absl::StatusOr<glean::v1::SweepPlan> ReadSweepPlan(const std::string& dir);

// The paths of the directory above, for the files more than one step reads or writes.
std::string TrialDir(const std::string& dir, int index);
std::string TrialConfigPath(const std::string& dir, int index);
std::string TrialTrainDir(const std::string& dir, int index);  // the trial's TrainJob out_dir
std::string TrialResultPath(const std::string& dir, int index);
std::string TrialLogPath(const std::string& dir, int index);  // the local backend's
std::string ValidationPath(const std::string& dir);
std::string ValidationScenesPath(const std::string& dir);

// The refit's trial index: one past the last trial.
int RefitIndex(const glean::v1::SweepPlan& plan);

// Lays out the refit of trial `winner`: trials/<RefitIndex>/config.textproto and, unless it is
// there, DIR/data/all.npy, once the plan's training data is checked to be what the sweep id was
// made from. A refit of another trial there already is FAILED_PRECONDITION.
absl::Status PrepareRefit(const std::string& dir, const glean::v1::SweepPlan& plan, int winner);

// Letters, digits, '_' and '-' only, and not empty: a sweep's or an installed model's name.
bool IsPlainName(absl::string_view name);

// The held-out sequences of `count` out of `sequences`, chosen by a shuffle with `seed`, sorted.
std::vector<int> ValidationIndices(int sequences, int count, uint64_t seed);

}  // namespace glean::sweep

#endif  // GLEAN_SWEEP_SWEEP_DIRECTORY_H_
