#include "models/plan_loop.h"

#include <algorithm>
#include <limits>
#include <utility>

#include "absl/strings/str_cat.h"
#include "base/thread_pool.h"

namespace glean::models {
namespace {

using Shards = std::vector<std::unique_ptr<PlanShard>>;

// Where a candidate sits: its shard and its row there.
struct CandidateIndex {
  int shard = 0, row = 0;
};

// The candidate with the lowest loss of the last forward pass (the first of equals, in candidate
// order), and the mean loss.
CandidateIndex BestOf(const Shards& shards, int candidates, double* best_loss, double* mean_loss) {
  CandidateIndex best;
  *best_loss = std::numeric_limits<double>::infinity();
  double sum = 0;
  for (int s = 0; s < static_cast<int>(shards.size()); ++s) {
    const VecX<float>& rows = shards[s]->row_loss();
    for (int i = 0; i < rows.size(); ++i) {
      sum += rows[i];
      if (rows[i] < *best_loss) *best_loss = rows[i], best = {s, i};
    }
  }
  *mean_loss = sum / candidates;
  return best;
}

// The progress report after `done` iterations.
PlanProgress Report(const Shards& shards, const PlanFrames& frames, const PlanOptions& options,
                    int timesteps, int done) {
  PlanProgress p;
  p.iteration = done;
  const CandidateIndex b = BestOf(shards, options.candidates, &p.best_loss, &p.mean_loss);
  PlanShard& shard = *shards[b.shard];
  p.goal_error = GoalError(frames, shard.Decode(b.row, timesteps - 1));
  p.kld = shard.Kld(b.row).sum();
  if (options.progress_plan) {
    // A forward pass of the best candidate's shard after the update, with the draws the next
    // iteration makes anyway; the next iteration recomputes everything, so the plan's course
    // does not depend on whether progress carries plans.
    shard.Forward(done, /*every_frame=*/true);
    p.best_plan = shard.Decode(b.row, 0);
  }
  return p;
}

// The result from the last forward pass, which computed every frame of every shard.
PlanResult Result(const PlanFamily& family, const Shards& shards, const PlanFrames& frames,
                  const PlanOptions& options) {
  const int T = family.timesteps();
  PlanResult result;
  double mean_loss;
  const CandidateIndex b = BestOf(shards, options.candidates, &result.loss, &mean_loss);
  result.best_candidate = b.row;
  for (int s = 0; s < b.shard; ++s) result.best_candidate += shards[s]->row_loss().size();
  result.plan = shards[b.shard]->Decode(b.row, 0);
  result.goal_error = GoalError(frames, result.plan);
  result.kld_per_step = shards[b.shard]->Kld(b.row);
  result.kld_sum = result.kld_per_step.sum();
  result.kld_mean = result.kld_sum / T;
  result.iterations = options.iterations;
  result.complexity = family.Complexity(result.kld_per_step);
  double complexity = 0;
  for (double c : result.complexity) complexity += c;
  result.reconstruction = result.loss - complexity;
  for (const auto& shard : shards) {
    const VecX<float>& rows = shard->row_loss();
    for (int i = 0; i < rows.size(); ++i) result.candidate_loss.push_back(rows[i]);
  }
  if (options.all_candidates) {
    for (const auto& shard : shards) {
      for (int i = 0; i < shard->row_loss().size(); ++i) {
        result.candidates.push_back(shard->Decode(i, 0));
      }
    }
  }
  return result;
}

}  // namespace

absl::StatusOr<PlanResult> RunPlanLoop(const PlanFamily& family, const PlanFrames& frames,
                                       const PlanOptions& options,
                                       const PlanProgressCallback& progress,
                                       const PlanCancelled& cancelled) {
  const int K = options.candidates, T = family.timesteps();
  Shards shards;
  for (int s = 0; s < options.batch_shards; ++s) {
    shards.push_back(family.MakeShard(ShardOf(s, options.batch_shards, K), K));
  }
  const int threads = options.threads > 0 ? options.threads : ThreadPool::HardwareThreads();
  ThreadPool pool(std::min(threads, options.batch_shards));
  const int shard_count = static_cast<int>(shards.size());

  for (int it = 0; it < options.iterations; ++it) {
    if (cancelled && cancelled()) {
      return absl::CancelledError(absl::StrCat("plan cancelled before iteration ", it + 1));
    }
    pool.ParallelFor(shard_count, [&](int s) { shards[s]->Step(it); });
    const bool report = (it + 1) % options.progress_interval == 0 || it + 1 == options.iterations;
    if (progress && report && !progress(Report(shards, frames, options, T, it + 1))) {
      return absl::CancelledError(absl::StrCat("plan cancelled after iteration ", it + 1));
    }
  }

  // Score every candidate once more after the last update, computing every frame this time.
  pool.ParallelFor(shard_count,
                   [&](int s) { shards[s]->Forward(options.iterations, /*every_frame=*/true); });
  return Result(family, shards, frames, options);
}

}  // namespace glean::models
