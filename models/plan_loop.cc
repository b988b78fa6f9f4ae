#include "models/plan_loop.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "absl/strings/str_cat.h"
#include "base/status_macros.h"
#include "base/thread_pool.h"
#include "models/warm_start.h"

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

// The progress report after `done` iterations of a run that started at iteration `first`.
PlanProgress Report(const Shards& shards, const PlanFrames& frames, int candidates,
                    bool progress_plan, int timesteps, uint64_t first, int done) {
  PlanProgress p;
  p.iteration = done;
  const CandidateIndex b = BestOf(shards, candidates, &p.best_loss, &p.mean_loss);
  PlanShard& shard = *shards[b.shard];
  p.goal_deviation = GoalDeviation(frames, shard.Decode(b.row, timesteps - 1));
  p.kld = shard.Kld(b.row).sum();
  if (progress_plan) {
    // A forward pass of the best candidate's shard after the update, with the draws the next
    // iteration makes anyway; the next iteration recomputes everything, so the plan's course
    // does not depend on whether progress carries plans.
    shard.Forward(first + done, /*every_frame=*/true);
    p.best_plan = shard.Decode(b.row, 0);
  }
  return p;
}

}  // namespace

PlanLoop::PlanLoop(const PlanFamily& family, const PlanFrames& frames, int candidates,
                   int batch_shards, int threads)
    : family_(family), frames_(frames), candidates_(candidates), threads_(threads) {
  for (int s = 0; s < batch_shards; ++s) {
    shards_.push_back(family.MakeShard(ShardOf(s, batch_shards, candidates), candidates));
  }
  pool_ = std::make_unique<ThreadPool>(std::min(threads, batch_shards));
}

PlanLoop::~PlanLoop() = default;

void PlanLoop::StartFromTrained(const std::vector<int>& sequences) {
  const int shard_count = static_cast<int>(shards_.size());
  const int n = static_cast<int>(sequences.size());
  for (int s = 0; s < shard_count; ++s) {
    const ShardRange range = ShardOf(s, shard_count, candidates_);
    for (int i = 0; i < range.rows; ++i)
      shards_[s]->LoadTrained(i, sequences[(range.first + i) % n]);
  }
}

absl::StatusOr<int> PlanLoop::Iterate(uint64_t first, int count, int progress_interval,
                                      bool progress_plan, const PlanProgressCallback& progress,
                                      const PlanCancelled& cancelled, const StopRule& stop) {
  const int shard_count = static_cast<int>(shards_.size());
  std::vector<double> lowest;  // with a stop rule: the lowest loss seen after each iteration
  for (int it = 0; it < count; ++it) {
    if (cancelled && cancelled()) {
      return absl::CancelledError(absl::StrCat("plan cancelled before iteration ", it + 1));
    }
    pool_->ParallelFor(shard_count, [&](int s) { shards_[s]->Step(first + it); });
    bool converged = false;
    if (stop.window > 0) {
      double best, mean;
      BestOf(shards_, candidates_, &best, &mean);
      lowest.push_back(lowest.empty() ? best : std::min(lowest.back(), best));
      if (it + 1 > stop.window) {
        const double now = lowest.back(), before = lowest[it - stop.window];
        converged = before - now < stop.tolerance * std::abs(now);
      }
    }
    const bool report = (it + 1) % progress_interval == 0 || it + 1 == count || converged;
    if (progress && report &&
        !progress(Report(shards_, frames_, candidates_, progress_plan, family_.timesteps(), first,
                         it + 1))) {
      return absl::CancelledError(absl::StrCat("plan cancelled after iteration ", it + 1));
    }
    if (converged) return it + 1;
  }
  return count;
}

void PlanLoop::Score(uint64_t iteration) {
  pool_->ParallelFor(static_cast<int>(shards_.size()),
                     [&](int s) { shards_[s]->Forward(iteration, /*every_frame=*/true); });
}

PlanResult PlanLoop::Result(int iterations, bool all_candidates) const {
  const int T = family_.timesteps();
  const Shards& shards = shards_;
  PlanResult result;
  double mean_loss;
  const CandidateIndex b = BestOf(shards, candidates_, &result.loss, &mean_loss);
  result.best_candidate = b.row;
  for (int s = 0; s < b.shard; ++s) result.best_candidate += shards[s]->row_loss().size();
  result.plan = shards[b.shard]->Decode(b.row, 0);
  result.goal_deviation = GoalDeviation(frames_, result.plan);
  result.kld_per_step = shards[b.shard]->Kld(b.row);
  result.kld_sum = result.kld_per_step.sum();
  result.kld_mean = result.kld_sum / T;
  result.iterations = iterations;
  result.complexity = family_.Complexity(result.kld_per_step);
  double complexity = 0;
  for (double c : result.complexity) complexity += c;
  result.reconstruction = result.loss - complexity;
  for (const auto& shard : shards) {
    const VecX<float>& rows = shard->row_loss();
    for (int i = 0; i < rows.size(); ++i) result.candidate_loss.push_back(rows[i]);
  }
  if (all_candidates) {
    for (const auto& shard : shards) {
      for (int i = 0; i < shard->row_loss().size(); ++i) {
        result.candidates.push_back(shard->Decode(i, 0));
      }
    }
  }
  return result;
}

Trajectory PlanLoop::DecodeBestAtMean() {
  double best_loss, mean_loss;
  const CandidateIndex b = BestOf(shards_, candidates_, &best_loss, &mean_loss);
  shards_[b.shard]->ForwardAtMean();
  return shards_[b.shard]->Decode(b.row, 0);
}

void PlanLoop::Narrow(int keep, int threads) {
  // Every candidate by its last loss, the first of equals in candidate order first.
  std::vector<std::pair<float, CandidateIndex>> ranked;
  for (int s = 0; s < static_cast<int>(shards_.size()); ++s) {
    const VecX<float>& rows = shards_[s]->row_loss();
    for (int i = 0; i < rows.size(); ++i) ranked.push_back({rows[i], {s, i}});
  }
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  const int shard_count = std::min(keep, static_cast<int>(shards_.size()));
  Shards kept;
  for (int s = 0; s < shard_count; ++s) {
    const ShardRange range = ShardOf(s, shard_count, keep);
    kept.push_back(family_.MakeShard(range, keep));
    for (int i = 0; i < range.rows; ++i) {
      const CandidateIndex from = ranked[range.first + i].second;
      kept.back()->CopyRow(*shards_[from.shard], from.row, i);
    }
  }
  shards_ = std::move(kept);
  candidates_ = keep;
  threads_ = threads;
  pool_ = std::make_unique<ThreadPool>(std::min(threads_, shard_count));
}

void PlanLoop::Retarget() {
  for (auto& shard : shards_) shard->Retarget();
}

absl::StatusOr<PlanResult> RunPlanLoop(const PlanFamily& family, const PlanFrames& frames,
                                       const PlanOptions& options,
                                       const PlanProgressCallback& progress,
                                       const PlanCancelled& cancelled) {
  const int threads = options.threads > 0 ? options.threads : ThreadPool::HardwareThreads();
  PlanLoop loop(family, frames, options.candidates, options.batch_shards, threads);
  return RunFirstPlan(family, frames, options, progress, cancelled, &loop);
}

absl::StatusOr<PlanResult> RunFirstPlan(const PlanFamily& family, const PlanFrames& frames,
                                        const PlanOptions& options,
                                        const PlanProgressCallback& progress,
                                        const PlanCancelled& cancelled, PlanLoop* loop) {
  if (options.warm_start) GLEAN_RETURN_IF_ERROR(StartFromNearestTrained(family, frames, loop));
  GLEAN_ASSIGN_OR_RETURN(
      const int ran,
      loop->Iterate(0, options.iterations, options.progress_interval, options.progress_plan,
                    progress, cancelled, StopRule{options.stop_window, options.stop_tolerance}));
  // Score every candidate once more after the last update, computing every frame this time.
  loop->Score(ran);
  PlanResult result = loop->Result(ran, options.all_candidates);
  if (ran < options.iterations) result.stop_reason = StopReason::kConverged;
  return result;
}

}  // namespace glean::models
