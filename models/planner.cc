#include "models/planner.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "absl/strings/str_cat.h"
#include "base/thread_pool.h"
#include "models/adam.h"
#include "models/closed_loop_planner.h"
#include "models/noise.h"
#include "models/pvrnn_kernel.h"

namespace glean::models {
namespace {

// One fixed slice of the candidates with its own A, optimiser and workspace.
struct PlanShard {
  int first = 0;
  ShardInputs<float> inputs;
  std::unique_ptr<PvrnnKernel<float>> kernel;
  std::vector<MatR<float>> a_grad;
  std::vector<Adam<float>> adam;  // per layer, over that layer's A
};

absl::Status CheckFrame(const VecX<double>& v, int expected, const char* field) {
  if (v.size() != expected) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, " has ", v.size(), " values; the model needs ", expected));
  }
  for (int j = 0; j < v.size(); ++j) {
    if (!std::isfinite(v[j])) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, "[", j, "] = ", v[j], " is not finite"));
    }
  }
  return absl::OkStatus();
}

absl::Status CheckOptions(const PlanOptions& o) {
  if (o.iterations < 1 || o.iterations > 100000) {
    return absl::InvalidArgumentError(
        absl::StrCat("iterations = ", o.iterations, "; need 1..100000"));
  }
  if (!(o.rate > 0 && o.rate <= 10)) {
    return absl::InvalidArgumentError(absl::StrCat("rate = ", o.rate, "; need (0, 10]"));
  }
  if (o.candidates < 1 || o.candidates > 10000) {
    return absl::InvalidArgumentError(
        absl::StrCat("candidates = ", o.candidates, "; need 1..10000"));
  }
  if (o.progress_interval < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("progress_interval = ", o.progress_interval, "; need >= 1"));
  }
  if (o.batch_shards < 1 || o.batch_shards > o.candidates) {
    return absl::InvalidArgumentError(absl::StrCat("batch_shards = ", o.batch_shards, "; need 1..",
                                                   o.candidates, " (the candidates)"));
  }
  return absl::OkStatus();
}

// 1 on the channels of `dims`, 0 elsewhere.
VecX<float> ChannelMask(const Codec& codec, const std::vector<int>& dims) {
  VecX<float> mask = VecX<float>::Zero(codec.channels());
  for (int d : dims) mask.segment(codec.offset(d), codec.dim(d).bins).setOnes();
  return mask;
}

}  // namespace

absl::Status CheckHoldOptions(const PlanOptions& o, int timesteps, int dims) {
  if (o.hold_frames < 0 || o.hold_frames > timesteps - 2) {
    return absl::InvalidArgumentError(absl::StrCat("hold_frames = ", o.hold_frames, "; need 0..",
                                                   timesteps - 2,
                                                   " (the frames between the first and the last)"));
  }
  if (o.hold_frames == 0) return absl::OkStatus();
  if (o.hold_dims.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "hold_dims is empty; hold_frames = ", o.hold_frames, " needs the dims to hold"));
  }
  std::vector<bool> seen(std::max(dims, 0), false);
  for (size_t i = 0; i < o.hold_dims.size(); ++i) {
    const int d = o.hold_dims[i];
    if (d < 0 || d >= dims) {
      return absl::InvalidArgumentError(
          absl::StrCat("hold_dims[", i, "] = ", d, "; need 0..", dims - 1, " (the model's dims)"));
    }
    if (seen[d]) {
      return absl::InvalidArgumentError(
          absl::StrCat("hold_dims[", i, "] = ", d, " is given twice"));
    }
    seen[d] = true;
  }
  return absl::OkStatus();
}

PlanOptions DefaultPlanOptions(const Model& model) {
  PlanOptions o;
  o.iterations = model.plan_defaults.iterations;
  o.rate = model.plan_defaults.rate;
  o.candidates = model.plan_defaults.candidates;
  return o;
}

absl::StatusOr<PlanResult> Plan(const Model& model, const VecX<double>& initial,
                                const VecX<double>& goal, const PlanOptions& options,
                                const PlanProgressCallback& progress,
                                const PlanCancelled& cancelled) {
  const NetworkSpec& spec = model.spec;
  const int T = spec.timesteps, D = spec.codec.raw_dims(), C = spec.codec.channels(),
            L = spec.num_layers();
  std::vector<int> goal_dims = spec.goal_dims;
  if (goal_dims.empty()) {
    for (int j = 0; j < D; ++j) goal_dims.push_back(j);
  }
  if (absl::Status s = CheckOptions(options); !s.ok()) return s;
  if (absl::Status s = CheckHoldOptions(options, T, D); !s.ok()) return s;
  if (absl::Status s = CheckFrame(initial, D, "initial"); !s.ok()) return s;
  if (absl::Status s = CheckFrame(goal, static_cast<int>(goal_dims.size()), "goal"); !s.ok())
    return s;

  // The two scored frames, encoded; the goal frame only on the goal dims' channels.
  Trajectory init_raw = initial.transpose();
  Trajectory goal_raw(1, D);
  for (int j = 0; j < D; ++j) goal_raw(0, j) = spec.codec.dim(j).min;
  for (size_t g = 0; g < goal_dims.size(); ++g) goal_raw(0, goal_dims[g]) = goal[g];
  auto init_enc = spec.codec.Encode(init_raw);
  if (!init_enc.ok())
    return absl::InvalidArgumentError(absl::StrCat("initial: ", init_enc.status().message()));
  auto goal_enc = spec.codec.Encode(goal_raw);
  if (!goal_enc.ok())
    return absl::InvalidArgumentError(absl::StrCat("goal: ", goal_enc.status().message()));
  const VecX<float> goal_mask = ChannelMask(spec.codec, goal_dims);
  const int H = options.hold_frames;
  const VecX<float> hold_mask =
      ChannelMask(spec.codec, H > 0 ? options.hold_dims : std::vector<int>{});
  // Frame 0, the held frames 1..H, and the goal frame, ascending.
  std::vector<int> scored_steps = {0};
  for (int k = 1; k <= H; ++k) scored_steps.push_back(k);
  scored_steps.push_back(T - 1);
  // The reference weights both frames by T/3, plus 1 when the goal gives only some dims; a held
  // frame counts as much as the first.
  const double frame_weight = (T / 3.0 + (static_cast<int>(goal_dims.size()) < D ? 1.0 : 0.0)) / C;
  if (model.kind != "glean") {
    absl::StatusOr<ModelKind> kind = ParseModelKind(model.kind, "model kind");
    if (!kind.ok()) return kind.status();
    PlanFrames frames;
    frames.initial = initial;
    frames.goal = goal;
    frames.goal_dims = goal_dims;
    frames.initial_enc = *init_enc;
    frames.goal_enc = *goal_enc;
    frames.goal_mask = goal_mask;
    frames.frame_weight = frame_weight;
    frames.hold_frames = H;
    frames.hold_mask = hold_mask;
    return PlanClosedLoop(model, *kind, frames, options, progress, cancelled);
  }

  const ParamLayout layout(spec);
  FusedWeights<float> fused;
  fused.Compute(spec, layout, model.weights.data());
  AdamOptions adam;
  adam.learning_rate = options.rate;
  adam.epsilon = options.rate / 10;

  const int K = options.candidates;
  std::vector<PlanShard> shards(options.batch_shards);
  for (int s = 0; s < options.batch_shards; ++s) {
    PlanShard& shard = shards[s];
    const ShardRange range = ShardOf(s, options.batch_shards, K);
    shard.first = range.first;
    const int B = range.rows;
    ShardInputs<float>& in = shard.inputs;
    in.rows = B;
    in.weighted_target.setZero(C, T * B);
    in.log_target.setZero(C, T * B);
    for (int i = 0; i < B; ++i) {
      for (int c = 0; c < C; ++c) {
        const float initial_c = static_cast<float>((*init_enc)(0, c));
        SetTarget(&in, c, i, initial_c);
        for (int k = 1; k <= H; ++k) SetTarget(&in, c, k * B + i, initial_c * hold_mask[c]);
        SetTarget(&in, c, (T - 1) * B + i, static_cast<float>((*goal_enc)(0, c)) * goal_mask[c]);
      }
    }
    in.frame_weight.setZero(T * B);
    in.frame_weight.head((H + 1) * B).setConstant(static_cast<float>(frame_weight));
    in.frame_weight.tail(B).setConstant(static_cast<float>(frame_weight));
    in.scored_steps = scored_steps;
    for (const LayerSpec& l : spec.layers) {
      in.a.push_back(MatR<float>::Zero(2 * l.z_units, T * B));
      in.eps.emplace_back(l.z_units, T * B);
      shard.a_grad.emplace_back(2 * l.z_units, T * B);
      shard.adam.emplace_back(2 * l.z_units * T * B, adam);
    }
    shard.kernel = std::make_unique<PvrnnKernel<float>>(spec, layout, B);
  }
  const int threads = options.threads > 0 ? options.threads : ThreadPool::HardwareThreads();
  ThreadPool pool(std::min(threads, options.batch_shards));

  auto draw_noise = [&](PlanShard& shard, uint64_t iteration) {
    const CounterRng noise = NoiseStream(options.seed, NoisePurpose::kPosterior, iteration);
    for (int l = 0; l < L; ++l) FillNormals(noise, l, shard.first, K, T, &shard.inputs.eps[l]);
  };
  // The best candidate of the last forward pass: (shard, row).
  auto best_of = [&](double* best_loss, double* mean_loss) {
    std::pair<int, int> best{0, 0};
    *best_loss = std::numeric_limits<double>::infinity();
    double sum = 0;
    for (int s = 0; s < static_cast<int>(shards.size()); ++s) {
      const VecX<float>& rows = shards[s].kernel->loss().row_loss;
      for (int i = 0; i < rows.size(); ++i) {
        sum += rows[i];
        if (rows[i] < *best_loss) *best_loss = rows[i], best = {s, i};
      }
    }
    *mean_loss = sum / K;
    return best;
  };
  auto decode = [&](int s, int i, int steps_from) {
    const PlanShard& shard = shards[s];
    const int B = shard.inputs.rows;
    MatR<double> enc(T - steps_from, C);
    for (int k = steps_from; k < T; ++k) {
      for (int c = 0; c < C; ++c) enc(k - steps_from, c) = shard.kernel->output()(k * B + i, c);
    }
    return spec.codec.DecodeExpectation(enc);
  };
  auto goal_error = [&](const Trajectory& last_frame) {
    double e = 0;
    for (size_t g = 0; g < goal_dims.size(); ++g) {
      const double diff = last_frame(last_frame.rows() - 1, goal_dims[g]) - goal[g];
      e += diff * diff;
    }
    return e;
  };
  auto kld_of = [&](int s, int i) {
    const int B = shards[s].inputs.rows;
    MatR<double> kl(T, L);
    for (int k = 0; k < T; ++k) {
      for (int l = 0; l < L; ++l) kl(k, l) = shards[s].kernel->kl()(k * B + i, l);
    }
    return kl;
  };

  for (int it = 0; it < options.iterations; ++it) {
    if (cancelled && cancelled()) {
      return absl::CancelledError(absl::StrCat("plan cancelled before iteration ", it + 1));
    }
    pool.ParallelFor(static_cast<int>(shards.size()), [&](int s) {
      PlanShard& shard = shards[s];
      draw_noise(shard, it);
      shard.kernel->Forward(model.weights.data(), fused, shard.inputs);
      shard.kernel->Backward(model.weights.data(), fused, shard.inputs, nullptr, &shard.a_grad);
      for (int l = 0; l < L; ++l)
        shard.adam[l].Step(shard.inputs.a[l].data(), shard.a_grad[l].data());
    });
    const bool report = (it + 1) % options.progress_interval == 0 || it + 1 == options.iterations;
    if (progress && report) {
      PlanProgress p;
      p.iteration = it + 1;
      const auto [s, i] = best_of(&p.best_loss, &p.mean_loss);
      p.goal_error = goal_error(decode(s, i, T - 1));
      p.kld = kld_of(s, i).sum();
      if (options.progress_plan) {
        // A forward pass of the best candidate's shard at every step, with the noise the next
        // iteration draws anyway; the next iteration recomputes everything, so the plan's
        // course does not depend on whether progress carries plans.
        PlanShard& shard = shards[s];
        draw_noise(shard, it + 1);
        shard.inputs.scored_steps.resize(T);
        for (int k = 0; k < T; ++k) shard.inputs.scored_steps[k] = k;
        shard.kernel->Forward(model.weights.data(), fused, shard.inputs);
        p.best_plan = decode(s, i, 0);
        shard.inputs.scored_steps = scored_steps;
      }
      if (!progress(p))
        return absl::CancelledError(absl::StrCat("plan cancelled after iteration ", it + 1));
    }
  }

  // Score every candidate once more after the last update, decoding every step this time.
  pool.ParallelFor(static_cast<int>(shards.size()), [&](int s) {
    PlanShard& shard = shards[s];
    draw_noise(shard, options.iterations);
    shard.inputs.scored_steps.resize(T);
    for (int k = 0; k < T; ++k) shard.inputs.scored_steps[k] = k;
    shard.kernel->Forward(model.weights.data(), fused, shard.inputs);
  });
  PlanResult result;
  double mean_loss;
  const auto [bs, bi] = best_of(&result.loss, &mean_loss);
  result.best_candidate = shards[bs].first + bi;
  result.plan = decode(bs, bi, 0);
  result.goal_error = goal_error(result.plan);
  result.kld_per_step = kld_of(bs, bi);
  result.kld_sum = result.kld_per_step.sum();
  result.kld_mean = result.kld_sum / T;
  result.iterations = options.iterations;
  double complexity = 0;
  for (int l = 0; l < L; ++l) {
    const double per_unit = 2.0 / spec.layers[l].z_units;
    double c = spec.w_init * per_unit * result.kld_per_step(0, l);
    for (int k = 1; k < T; ++k) c += spec.layers[l].w * per_unit * result.kld_per_step(k, l);
    result.complexity.push_back(c);
    complexity += c;
  }
  result.reconstruction = result.loss - complexity;
  for (const PlanShard& shard : shards) {
    for (int i = 0; i < shard.inputs.rows; ++i)
      result.candidate_loss.push_back(shard.kernel->loss().row_loss[i]);
  }
  if (options.all_candidates) {
    for (int s = 0; s < static_cast<int>(shards.size()); ++s) {
      for (int i = 0; i < shards[s].inputs.rows; ++i) result.candidates.push_back(decode(s, i, 0));
    }
  }
  return result;
}

}  // namespace glean::models
