// A tiny meta-prior sweep of the paper's 2D network for tests: two meta-priors x two seeds, a few
// hundred epochs, short plans; it runs in seconds and still gives four different networks.
#ifndef GLEAN_TESTS_TESTING_TINY_SWEEP_H_
#define GLEAN_TESTS_TESTING_TINY_SWEEP_H_

#include <string>

#include "base/atomic_file.h"
#include "tests/testing/branching_config.h"
#include "tests/testing/sanitized.h"

namespace glean::testing {

// The epochs of a tiny sweep's trials: fewer under the sanitizers, which train 10-30 times slower.
inline constexpr int kTinySweepEpochs = kSanitized ? 40 : 300;

// The head of an arm sweep config: the shipped intermediate arm network as the base, trained on
// data/arm_refspread; a test adds its grid, split and scoring.
inline constexpr char kArmSweepHead[] =
    "name: 'arm'\n"
    "base_config: '" GLEAN_SOURCE_DIR
    "/models/configs/arm_refspread_intermediate.textproto'\n"
    "train_data: '" GLEAN_SOURCE_DIR "/data/arm_refspread/train.csv'\n";

// Writes dir/base.textproto and dir/sweep.textproto, the trials checkpointing every
// `checkpoint_interval` epochs; returns the sweep config's path.
inline std::string WriteTinySweep(const std::string& dir, int epochs = kTinySweepEpochs,
                                  int checkpoint_interval = 100) {
  const std::string interval = std::to_string(checkpoint_interval);
  const std::string base = std::string(kBranchingConfigHead) +
                           "seed: 0\nepochs: 1000\ncheckpoint_interval: " + interval +
                           "\nprogress_interval: " + interval +
                           "\nbatch_shards: 2\n"
                           "train_data: \"" GLEAN_SOURCE_DIR
                           "/data/branching_path/train/path_2g_60_softmax10.npy\"\n"
                           "plan_defaults { iterations: 40 rate: 0.05 candidates: 8 }\n";
  const std::string sweep =
      "name: \"tiny\"\nbase_config: \"base.textproto\"\n"
      "meta_prior { grid { values: [0.001, 0.1] } }\n"
      "meta_prior { times_layer_1: 0.5 }\n"
      "seeds: [0, 1]\nepochs: " +
      std::to_string(epochs) +
      "\nvalidation { sequences: 6 seed: 3 }\n"
      "scoring { runs: 2 }\n"
      "marks { label: \"paper intermediate\" meta_prior: 0.01 }\n";
  (void)WriteFileAtomically(dir + "/base.textproto", base);
  (void)WriteFileAtomically(dir + "/sweep.textproto", sweep);
  return dir + "/sweep.textproto";
}

}  // namespace glean::testing

#endif  // GLEAN_TESTS_TESTING_TINY_SWEEP_H_
