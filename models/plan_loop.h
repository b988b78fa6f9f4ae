// The one optimisation loop behind every plan, whatever the model family: K candidates split
// over fixed shards, Adam on each family's plan variables, cancellation and progress between
// iterations, the best candidate by its loss, a final scoring pass and the result. A family
// (PV-RNN: A over every step; SI: the initial latent's A; FM: the motor plan u) brings its own
// variables and its forward and backward passes as a PlanFamily.
#ifndef GLEAN_MODELS_PLAN_LOOP_H_
#define GLEAN_MODELS_PLAN_LOOP_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "base/thread_pool.h"
#include "models/eigen_types.h"
#include "models/kernel_shards.h"
#include "models/plan.h"
#include "models/plan_frames.h"

namespace glean::models {

// One fixed slice of the candidates with its own plan variables, optimiser and workspace. Owned
// by the loop; one thread at a time; not thread-safe.
class PlanShard {
 public:
  virtual ~PlanShard() = default;
  // One optimiser iteration: the forward pass with the draws of `iteration`, the backward pass
  // and an Adam step on the plan variables.
  virtual void Step(uint64_t iteration) = 0;
  // A forward pass only, with the draws of `iteration` and the current variables; with
  // `every_frame` the output of every frame is computed, so that Decode may read all of it.
  virtual void Forward(uint64_t iteration, bool every_frame) = 0;
  // A forward pass computing every frame with the current variables and the posterior at its
  // mean (every eps 0); FM, which draws no noise, makes its Forward pass.
  virtual void ForwardAtMean() = 0;
  // Per row (candidate of this shard), the loss of the last forward pass.
  virtual const VecX<float>& row_loss() const = 0;
  // Row `row`'s plan from the last forward pass, raw, frames first_frame..T-1. Frames before
  // T-1 need a forward pass with every_frame.
  virtual Trajectory Decode(int row, int first_frame) const = 0;
  // Row `row`'s unweighted KL(q||p) from the last forward pass, [T, L] (0 where it has none).
  virtual MatR<double> Kld(int row) const = 0;
  // Online planning: reads the family's frames again (more observed frames, a moved window)
  // and lays them onto every row's targets; variables of steps that left the window freeze.
  virtual void Retarget() = 0;
  // Online planning: row `to_row` takes row `from_row` of `from` (a shard of the same family):
  // its plan variables and their optimiser state.
  virtual void CopyRow(const PlanShard& from, int from_row, int to_row) = 0;
  // Warm starts (warm_start.h): row `row` takes the plan variables the model inferred for its
  // training sequence `sequence`. Before the first Step only; only where the family's
  // has_trained_variables().
  virtual void LoadTrained(int row, int sequence) = 0;
};

// A model family's side of the loop: it makes the shards and weighs the KL into complexity.
// Constant while the loop runs and read by every shard; must outlive the loop.
class PlanFamily {
 public:
  explicit PlanFamily(int timesteps) : timesteps_(timesteps) {}
  virtual ~PlanFamily() = default;
  int timesteps() const { return timesteps_; }  // T, the frames of a plan
  // The shard of candidates [range.first, range.first + range.rows) of `candidates`.
  virtual std::unique_ptr<PlanShard> MakeShard(ShardRange range, int candidates) const = 0;
  // Per layer, the weighted complexity term of a candidate with this KL ([T, L]).
  virtual std::vector<double> Complexity(const MatR<double>& kld_per_step) const = 0;
  // The trained sequences whose plan variables a shard can load (PlanShard::LoadTrained): the
  // model's sequences where it holds their A (GLean, SI), else 0 (FM plans motor commands).
  virtual int trained_sequences() const = 0;

 private:
  const int timesteps_;
};

// The shards of one plan and the pool that runs them: K candidates split over fixed shards,
// iterated, scored and narrowed. Owned by one caller; not thread-safe. The family must outlive it.
class PlanLoop {
 public:
  // REQUIRES: 1 <= batch_shards <= candidates; threads >= 1.
  PlanLoop(const PlanFamily& family, const PlanFrames& frames, int candidates, int batch_shards,
           int threads);
  ~PlanLoop();
  PlanLoop(const PlanLoop&) = delete;
  PlanLoop& operator=(const PlanLoop&) = delete;

  int candidates() const { return candidates_; }

  // Candidate c starts from the trained sequence sequences[c % sequences.size()]
  // (PlanShard::LoadTrained). Before the first Iterate; REQUIRES: sequences not empty, each
  // below the family's trained_sequences().
  void StartFromTrained(const std::vector<int>& sequences);

  // Iterations first..first+count-1 of every shard (the draws of each iteration number),
  // reporting progress every progress_interval iterations and at the last (iteration counts
  // from 1 within this call). With stop.window > 0 it ends early once the lowest loss seen has
  // improved by less than stop.tolerance x its magnitude over the last stop.window iterations.
  // Returns the iterations run. CANCELLED when `cancelled` says so before an iteration or
  // `progress` returns false.
  absl::StatusOr<int> Iterate(uint64_t first, int count, int progress_interval, bool progress_plan,
                              const PlanProgressCallback& progress, const PlanCancelled& cancelled,
                              const StopRule& stop = {});
  // A forward pass of every shard with the draws of `iteration`, computing every frame.
  void Score(uint64_t iteration);
  // The result from the last Score; `iterations` is reported as done.
  PlanResult Result(int iterations, bool all_candidates) const;
  // The whole plan of the candidate of lowest loss in the last pass, decoded from one more
  // forward pass of its shard with the posterior at its mean (PlanShard::ForwardAtMean). That
  // shard's losses are then the mean pass's: call it after Result, before Narrow.
  Trajectory DecodeBestAtMean();
  // Keeps the `keep` candidates of lowest loss in the last pass, best first, in
  // min(keep, shards) shards on at most min(that, threads) threads from then on.
  // REQUIRES: 1 <= keep <= candidates(); threads >= 1.
  void Narrow(int keep, int threads);
  // Every shard re-reads the family's frames (PlanShard::Retarget).
  void Retarget();

 private:
  const PlanFamily& family_;
  const PlanFrames& frames_;
  int candidates_;
  int threads_;
  std::vector<std::unique_ptr<PlanShard>> shards_;
  std::unique_ptr<ThreadPool> pool_;
};

// The offline plan on `loop` (made for options.candidates in options.batch_shards shards): its
// candidates started from the nearest trained sequences with options.warm_start, up to
// options.iterations iterations from iteration 0 (fewer when options.stop_window stops them),
// every candidate scored once more after the last update, and the result. An online planner's
// first step is this call, so that it is the offline plan bit for bit.
absl::StatusOr<PlanResult> RunFirstPlan(const PlanFamily& family, const PlanFrames& frames,
                                        const PlanOptions& options,
                                        const PlanProgressCallback& progress,
                                        const PlanCancelled& cancelled, PlanLoop* loop);

// An offline plan: up to options.iterations iterations (fewer when options.stop_window stops
// them) on a PlanLoop of options.candidates in options.batch_shards shards and
// min(threads, batch_shards) threads, the candidates started from the nearest trained sequences
// with options.warm_start, then every candidate scored once more after the last update, and
// the result.
// REQUIRES: options checked (CheckPlanOptions); `frames` the request the family plans for.
absl::StatusOr<PlanResult> RunPlanLoop(const PlanFamily& family, const PlanFrames& frames,
                                       const PlanOptions& options,
                                       const PlanProgressCallback& progress,
                                       const PlanCancelled& cancelled);

}  // namespace glean::models

#endif  // GLEAN_MODELS_PLAN_LOOP_H_
