// What the PV-RNN kernel and the FM/SI kernel share about the batch they run on: the fixed split
// of the batch rows into shards (the training and the plan loops split theirs with ShardOf), the
// loss terms of one shard's pass, and the width of the stacked state of all layers.
#ifndef GLEAN_MODELS_KERNEL_SHARDS_H_
#define GLEAN_MODELS_KERNEL_SHARDS_H_

#include <vector>

#include "models/eigen_types.h"
#include "models/network_spec.h"

namespace glean::models {

// The fixed split of `total` batch rows into `shards`: shard s holds [first, first + rows).
struct ShardRange {
  int first, rows;
};
inline ShardRange ShardOf(int s, int shards, int total) {
  const int first = s * total / shards;
  return {first, (s + 1) * total / shards - first};
}

// Loss terms of one pass over a shard.
template <typename S>
struct ShardLoss {
  double reconstruction = 0;       // sum of frame_weight * e
  std::vector<double> complexity;  // per layer: REG_l = sum of w * kappa (<= 0)
  VecX<S> row_loss;                // per batch row: its reconstruction - sum_l its REG_l
};

// The width of the stacked state of all layers: the total neurons, padded to 32 or 64 where
// that fits, so that the per-step products run on fixed-size rows. Padding units stay 0.
inline int StackedWidth(const NetworkSpec& spec) {
  const int n = spec.total_neurons();
  return n <= 32 ? 32 : n <= 64 ? 64 : n;
}

}  // namespace glean::models

#endif  // GLEAN_MODELS_KERNEL_SHARDS_H_
