#include "models/closed_loop_planner.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>

#include "absl/strings/str_cat.h"
#include "base/thread_pool.h"
#include "models/adam.h"
#include "models/closed_loop_kernel.h"
#include "models/noise.h"

namespace glean::models {
namespace {

// FM's initial motor variables: u of the initial motor value, its fraction of the codec range
// kept this far from 0 and 1, plus this much standard-normal noise.
constexpr double kMotorFractionMargin = 1e-3;
constexpr double kMotorInitNoise = 0.3;

// One fixed slice of the candidates with its own variables, optimiser and workspace.
struct PlanShard {
  int first = 0;
  ClosedLoopInputs<float> inputs;
  std::unique_ptr<ClosedLoopKernel<float>> kernel;
  std::vector<MatR<float>> a_grad;  // SI, per layer [2Z, B]
  std::vector<Adam<float>> adam;    // SI: per layer over A; FM: one over the motor variables
  MatR<float> motor;                // FM: u, [motor dims, S*B]
  MatR<float> motor_grad;
};

}  // namespace

template <typename S>
S MotorValue(const DimCodec& d, S u) {
  return static_cast<S>(d.min) + static_cast<S>(d.max - d.min) / (S(1) + std::exp(-u));
}

template <typename S>
void SetMotorInputs(const Codec& codec, const std::vector<int>& motor_dims, const MatR<S>& u,
                    int rows, MatR<S>* given) {
  using Row = Eigen::Array<S, 1, Eigen::Dynamic>;
  const Eigen::Index n = u.cols() - rows;
  Row x(n), best(n), sum(n);
  for (size_t m = 0; m < motor_dims.size(); ++m) {
    const DimCodec& d = codec.dim(motor_dims[m]);
    const int c0 = codec.offset(motor_dims[m]);
    const S lo = static_cast<S>(d.min), range = static_cast<S>(d.max - d.min);
    const S inv_sigma = static_cast<S>(1 / d.sigma);
    x = lo + range * (S(1) + (-u.row(m).tail(n).array()).exp()).inverse();
    // The codec's encoding (codec.h), with the largest exponent subtracted.
    best.setConstant(-std::numeric_limits<S>::infinity());
    for (int q = 0; q < d.bins; ++q) {
      auto a = given->row(c0 + q).tail(n).array();
      a = -(static_cast<S>(d.reference(q)) - x).square() * inv_sigma;
      best = best.max(a);
    }
    sum.setZero();
    for (int q = 0; q < d.bins; ++q) {
      auto a = given->row(c0 + q).tail(n).array();
      a = (a - best).exp();
      sum += a;
    }
    sum = sum.inverse();
    for (int q = 0; q < d.bins; ++q) given->row(c0 + q).tail(n).array() *= sum;
  }
}

template <typename S>
void MotorGradient(const Codec& codec, const std::vector<int>& motor_dims, const MatR<S>& u,
                   const MatR<S>& given, const MatR<S>& input_grad, int rows, MatR<S>* grad) {
  using Row = Eigen::Array<S, 1, Eigen::Dynamic>;
  grad->setZero(u.rows(), u.cols());
  const Eigen::Index n = u.cols() - rows;
  Row sig(n), pg(n), dx(n);
  for (size_t m = 0; m < motor_dims.size(); ++m) {
    const DimCodec& d = codec.dim(motor_dims[m]);
    const int c0 = codec.offset(motor_dims[m]);
    const S lo = static_cast<S>(d.min), range = static_cast<S>(d.max - d.min);
    // p_q = softmax_q(a_q), a_q = -(r_q - x)^2 / sigma: dL/dx = sum_q p_q a'_q (g_q - sum p g)
    // with a'_q = 2 (r_q - x) / sigma; x = min + (max - min) sigmoid(u).
    sig = (S(1) + (-u.row(m).tail(n).array()).exp()).inverse();
    pg.setZero();
    for (int q = 0; q < d.bins; ++q)
      pg += given.row(c0 + q).tail(n).array() * input_grad.row(c0 + q).tail(n).array();
    dx.setZero();
    for (int q = 0; q < d.bins; ++q) {
      const S r = static_cast<S>(d.reference(q));
      dx += given.row(c0 + q).tail(n).array() * (S(2) / static_cast<S>(d.sigma)) *
            (r - (lo + range * sig)) * (input_grad.row(c0 + q).tail(n).array() - pg);
    }
    grad->row(m).tail(n).array() = dx * range * sig * (S(1) - sig);
  }
}

template void SetMotorInputs<float>(const Codec&, const std::vector<int>&, const MatR<float>&, int,
                                    MatR<float>*);
template void SetMotorInputs<double>(const Codec&, const std::vector<int>&, const MatR<double>&,
                                     int, MatR<double>*);
template void MotorGradient<float>(const Codec&, const std::vector<int>&, const MatR<float>&,
                                   const MatR<float>&, const MatR<float>&, int, MatR<float>*);
template void MotorGradient<double>(const Codec&, const std::vector<int>&, const MatR<double>&,
                                    const MatR<double>&, const MatR<double>&, int, MatR<double>*);

absl::StatusOr<PlanResult> PlanClosedLoop(const Model& model, ModelKind kind,
                                          const PlanFrames& frames, const PlanOptions& options,
                                          const PlanProgressCallback& progress,
                                          const PlanCancelled& cancelled) {
  const NetworkSpec& spec = model.spec;
  const bool si = kind == ModelKind::kSi;
  const int T = spec.timesteps, D = spec.codec.raw_dims(), C = spec.codec.channels(),
            L = spec.num_layers(), S = ClosedLoopSteps(kind, spec);
  const ClosedLoopLayout layout(kind, spec);
  if (static_cast<int>(model.weights.size()) != layout.total()) {
    return absl::InvalidArgumentError(
        absl::StrCat("model: ", model.weights.size(), " weights; an ", ModelKindName(kind),
                     " model of this architecture has ", layout.total()));
  }
  std::vector<bool> in_goal(D, false);
  for (int g : frames.goal_dims) in_goal[g] = true;
  std::vector<int> motor_dims;
  for (int j = 0; j < D; ++j) {
    if (!in_goal[j]) motor_dims.push_back(j);
  }
  if (!si && motor_dims.empty()) {
    return absl::InvalidArgumentError(
        "model: the goal gives every dim, so an fm model has no motor inputs to plan");
  }

  ClosedLoopFused<float> fused;
  fused.Compute(kind, spec, layout, model.weights.data());
  AdamOptions adam;
  adam.learning_rate = options.rate;
  adam.epsilon = options.rate / 10;
  const float fw = static_cast<float>(frames.frame_weight);
  const CounterRng init_rng = NoiseStream(options.seed, NoisePurpose::kPlanInit, 0);

  const int K = options.candidates;
  std::vector<PlanShard> shards(options.batch_shards);
  for (int sh = 0; sh < options.batch_shards; ++sh) {
    PlanShard& shard = shards[sh];
    const ShardRange range = ShardOf(sh, options.batch_shards, K);
    shard.first = range.first;
    const int B = range.rows, SB = S * B;
    ClosedLoopInputs<float>& in = shard.inputs;
    in.rows = B;
    in.given.setZero(C, SB);
    in.feedback.setOnes(C);
    in.weighted_target.setZero(C, SB);
    in.log_target.setZero(C, SB);
    in.frame_weight.setZero(SB);
    in.scored.assign(S, false);
    in.scored[S - 1] = true;
    in.frame_weight.tail(B).setConstant(fw);
    for (int i = 0; i < B; ++i) {
      for (int c = 0; c < C; ++c) {
        SetClosedLoopTarget(&in, c, (S - 1) * B + i,
                            static_cast<float>(frames.goal_enc(0, c)) * frames.goal_mask[c]);
      }
    }
    // Held frames 1..H: SI's step k outputs frame k, FM's step k outputs frame k + 1.
    for (int k = 1; k <= frames.hold_frames; ++k) {
      const int step = si ? k : k - 1;
      in.scored[step] = true;
      in.frame_weight.segment(step * B, B).setConstant(fw);
      for (int i = 0; i < B; ++i) {
        for (int c = 0; c < C; ++c) {
          SetClosedLoopTarget(&in, c, step * B + i,
                              static_cast<float>(frames.initial_enc(0, c)) * frames.hold_mask[c]);
        }
      }
    }
    if (si) {
      in.scored[0] = true;
      in.frame_weight.head(B).setConstant(fw);
      for (int i = 0; i < B; ++i) {
        for (int c = 0; c < C; ++c)
          SetClosedLoopTarget(&in, c, i, static_cast<float>(frames.initial_enc(0, c)));
      }
      for (const LayerSpec& l : spec.layers) {
        in.a.push_back(MatR<float>::Zero(2 * l.z_units, B));
        in.eps.emplace_back(l.z_units, B);
        shard.a_grad.emplace_back(2 * l.z_units, B);
        shard.adam.emplace_back(2 * l.z_units * B, adam);
      }
    } else {
      for (int i = 0; i < B; ++i) {
        for (int c = 0; c < C; ++c) in.given(c, i) = static_cast<float>(frames.initial_enc(0, c));
      }
      for (int j : motor_dims) {
        in.feedback.segment(spec.codec.offset(j), spec.codec.dim(j).bins).setZero();
      }
      const int M = static_cast<int>(motor_dims.size());
      shard.motor.setZero(M, SB);
      for (int s = 1; s < S; ++s) {
        for (int i = 0; i < B; ++i) {
          const uint64_t row = static_cast<uint64_t>(shard.first + i) * S + s;
          for (int m = 0; m < M; ++m) {
            const DimCodec& d = spec.codec.dim(motor_dims[m]);
            const double f = std::clamp((frames.initial[motor_dims[m]] - d.min) / (d.max - d.min),
                                        kMotorFractionMargin, 1 - kMotorFractionMargin);
            shard.motor(m, s * B + i) = static_cast<float>(
                std::log(f / (1 - f)) + kMotorInitNoise * NormalAt(init_rng, row * M + m));
          }
        }
      }
      shard.adam.emplace_back(M * SB, adam);
    }
    shard.kernel = std::make_unique<ClosedLoopKernel<float>>(kind, spec, layout, B);
  }
  const int threads = options.threads > 0 ? options.threads : ThreadPool::HardwareThreads();
  ThreadPool pool(std::min(threads, options.batch_shards));

  // The inputs of an iteration: SI's noise, FM's motor inputs from the current variables.
  auto prepare = [&](PlanShard& shard, uint64_t iteration) {
    if (si) {
      const CounterRng noise = NoiseStream(options.seed, NoisePurpose::kPosterior, iteration);
      for (int l = 0; l < L; ++l) FillNormals(noise, l, shard.first, K, 1, &shard.inputs.eps[l]);
    } else {
      SetMotorInputs(spec.codec, motor_dims, shard.motor, shard.inputs.rows, &shard.inputs.given);
    }
  };
  auto best_of = [&](double* best_loss, double* mean_loss) {
    std::pair<int, int> best{0, 0};
    *best_loss = std::numeric_limits<double>::infinity();
    double sum = 0;
    for (int sh = 0; sh < static_cast<int>(shards.size()); ++sh) {
      const VecX<float>& rows = shards[sh].kernel->loss().row_loss;
      for (int i = 0; i < rows.size(); ++i) {
        sum += rows[i];
        if (rows[i] < *best_loss) *best_loss = rows[i], best = {sh, i};
      }
    }
    *mean_loss = sum / K;
    return best;
  };
  // The whole plan of candidate (shard, row) from the last forward pass, raw.
  auto decode = [&](int sh, int i) {
    const PlanShard& shard = shards[sh];
    const int B = shard.inputs.rows;
    const MatR<float>& y = shard.kernel->output();
    MatR<double> enc(T, C);
    if (si) {
      for (int k = 0; k < T; ++k) enc.row(k) = y.col(k * B + i).transpose().cast<double>();
      return spec.codec.DecodeExpectation(enc);
    }
    enc.row(0) = frames.initial_enc.row(0);
    for (int k = 1; k < T; ++k) enc.row(k) = y.col((k - 1) * B + i).transpose().cast<double>();
    Trajectory plan = spec.codec.DecodeExpectation(enc);
    plan.row(0) = frames.initial.transpose();
    // The motor dims of frames 1..T-2: the optimised inputs, exactly; the last frame's: the
    // prediction, which no input reads.
    for (int k = 1; k < S; ++k) {
      for (size_t m = 0; m < motor_dims.size(); ++m) {
        plan(k, motor_dims[m]) = MotorValue(spec.codec.dim(motor_dims[m]),
                                            static_cast<double>(shard.motor(m, k * B + i)));
      }
    }
    return plan;
  };
  auto goal_error = [&](const Trajectory& plan) {
    double e = 0;
    for (size_t g = 0; g < frames.goal_dims.size(); ++g) {
      const double diff = plan(plan.rows() - 1, frames.goal_dims[g]) - frames.goal[g];
      e += diff * diff;
    }
    return e;
  };
  auto kld_of = [&](int sh, int i) {
    MatR<double> kl = MatR<double>::Zero(T, L);
    if (si) {
      for (int l = 0; l < L; ++l) kl(0, l) = shards[sh].kernel->kl()(l, i);
    }
    return kl;
  };
  auto forward = [&](PlanShard& shard, uint64_t iteration) {
    prepare(shard, iteration);
    shard.kernel->Forward(model.weights.data(), fused, shard.inputs);
  };

  for (int it = 0; it < options.iterations; ++it) {
    if (cancelled && cancelled()) {
      return absl::CancelledError(absl::StrCat("plan cancelled before iteration ", it + 1));
    }
    pool.ParallelFor(static_cast<int>(shards.size()), [&](int sh) {
      PlanShard& shard = shards[sh];
      forward(shard, it);
      shard.kernel->Backward(model.weights.data(), fused, shard.inputs, nullptr,
                             si ? &shard.a_grad : nullptr);
      if (si) {
        for (int l = 0; l < L; ++l)
          shard.adam[l].Step(shard.inputs.a[l].data(), shard.a_grad[l].data());
      } else {
        MotorGradient(spec.codec, motor_dims, shard.motor, shard.inputs.given,
                      shard.kernel->input_grad(), shard.inputs.rows, &shard.motor_grad);
        shard.adam[0].Step(shard.motor.data(), shard.motor_grad.data());
      }
    });
    const bool report = (it + 1) % options.progress_interval == 0 || it + 1 == options.iterations;
    if (progress && report) {
      PlanProgress p;
      p.iteration = it + 1;
      const auto [sh, i] = best_of(&p.best_loss, &p.mean_loss);
      p.goal_error = goal_error(decode(sh, i));
      p.kld = kld_of(sh, i).sum();
      if (options.progress_plan) {
        // A forward pass of the best candidate's shard after the update, with the noise the
        // next iteration draws anyway; the next iteration recomputes everything.
        forward(shards[sh], it + 1);
        p.best_plan = decode(sh, i);
      }
      if (!progress(p))
        return absl::CancelledError(absl::StrCat("plan cancelled after iteration ", it + 1));
    }
  }

  // Score every candidate once more after the last update.
  pool.ParallelFor(static_cast<int>(shards.size()),
                   [&](int sh) { forward(shards[sh], options.iterations); });
  PlanResult result;
  double mean_loss;
  const auto [bs, bi] = best_of(&result.loss, &mean_loss);
  result.best_candidate = shards[bs].first + bi;
  result.plan = decode(bs, bi);
  result.goal_error = goal_error(result.plan);
  result.kld_per_step = kld_of(bs, bi);
  result.kld_sum = result.kld_per_step.sum();
  result.kld_mean = result.kld_sum / T;
  result.iterations = options.iterations;
  double complexity = 0;
  for (int l = 0; l < L; ++l) {
    const double c =
        si ? spec.w_init * 2.0 / spec.layers[l].z_units * result.kld_per_step(0, l) : 0.0;
    result.complexity.push_back(c);
    complexity += c;
  }
  result.reconstruction = result.loss - complexity;
  for (const PlanShard& shard : shards) {
    for (int i = 0; i < shard.inputs.rows; ++i)
      result.candidate_loss.push_back(shard.kernel->loss().row_loss[i]);
  }
  if (options.all_candidates) {
    for (int sh = 0; sh < static_cast<int>(shards.size()); ++sh) {
      for (int i = 0; i < shards[sh].inputs.rows; ++i) result.candidates.push_back(decode(sh, i));
    }
  }
  return result;
}

}  // namespace glean::models
