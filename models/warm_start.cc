#include "models/warm_start.h"

#include <algorithm>
#include <memory>
#include <numeric>

#include "models/kernel_shards.h"

namespace glean::models {

TrainedNeighbours NearestTrained(const PlanFamily& family, const PlanFrames& frames) {
  const int n = family.trained_sequences();
  std::unique_ptr<PlanShard> shard = family.MakeShard(ShardRange{0, n}, n);
  for (int i = 0; i < n; ++i) shard->LoadTrained(i, i);
  shard->ForwardAtMean();
  std::vector<double> distance(n);
  for (int i = 0; i < n; ++i) {
    const Trajectory reconstruction = shard->Decode(i, 0);
    const double initial = (reconstruction.row(0).transpose() - frames.initial).squaredNorm();
    distance[i] = initial + GoalDeviation(frames, reconstruction);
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
