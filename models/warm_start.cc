#include "models/warm_start.h"

#include <algorithm>
#include <memory>
#include <numeric>

#include "models/kernel_shards.h"

namespace glean::models {

namespace {

// Sequences reconstructed per forward pass: one shard of this many rows is reused for all N, so
// that its buffers (the targets and the kernel's workspace, sized for a plan's whole window) are
// allocated and cleared once rather than for all N rows at once.
constexpr int kRowsPerPass = 32;

}  // namespace

TrainedNeighbours NearestTrained(const PlanFamily& family, const PlanFrames& frames) {
  const int n = family.trained_sequences();
  const int rows = std::min(n, kRowsPerPass);
  std::unique_ptr<PlanShard> shard = family.MakeShard(ShardRange{0, rows}, rows);
  std::vector<double> distance(n);
  for (int first = 0; first < n; first += rows) {
    const int count = std::min(rows, n - first);
    // The rows past the last sequence repeat it; they are not read.
    for (int i = 0; i < rows; ++i) shard->LoadTrained(i, first + std::min(i, count - 1));
    shard->ForwardAtMean();
    for (int i = 0; i < count; ++i) {
      const Trajectory reconstruction = shard->Decode(i, 0);
      const double initial = (reconstruction.row(0).transpose() - frames.initial).squaredNorm();
      distance[first + i] = initial + GoalDeviation(frames, reconstruction);
    }
  }
  TrainedNeighbours out;
  out.sequences.resize(n);
  std::iota(out.sequences.begin(), out.sequences.end(), 0);
  std::stable_sort(out.sequences.begin(), out.sequences.end(),
                   [&](int a, int b) { return distance[a] < distance[b]; });
  for (int s : out.sequences) out.distances.push_back(distance[s]);
  return out;
}

absl::Status StartFromNearestTrained(const PlanFamily& family, const PlanFrames& frames,
                                     PlanLoop* loop) {
  if (family.trained_sequences() == 0) {
    return absl::InvalidArgumentError(
        "warm_start: this model holds no trained plan variables to start from (an fm model "
        "plans motor commands); plan it without warm_start");
  }
  loop->StartFromTrained(NearestTrained(family, frames).sequences);
  return absl::OkStatus();
}

}  // namespace glean::models
