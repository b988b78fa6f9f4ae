// Adam as TF1's AdamOptimizer computes it (docs/numerics.md sec. 4): the epsilon-hat form,
//   lr_t = lr sqrt(1 - b2^t) / (1 - b1^t);  theta -= lr_t m / (sqrt(v) + eps),
// with eps not bias-corrected.
#ifndef GLEAN_MODELS_ADAM_H_
#define GLEAN_MODELS_ADAM_H_

#include <cmath>
#include <cstdint>

#include "models/eigen_types.h"

namespace glean::models {

struct AdamOptions {
  double learning_rate = 0.001;
  double epsilon = 1e-4;  // the reference uses learning_rate / 10
  double beta1 = 0.9;
  double beta2 = 0.999;
};

// Adam state for one flat group of variables. A value type; not thread-safe.
template <typename S>
class Adam {
 public:
  Adam() = default;
  Adam(int size, AdamOptions options)
      : options_(options), m_(VecX<S>::Zero(size)), v_(VecX<S>::Zero(size)) {}

  // One update of `params` (size()) by `grad`.
  void Step(S* params, const S* grad) { Update(params, grad, 0, size(), BeginStep()); }

  // A step in parts, for callers that update disjoint ranges on several threads: BeginStep once,
  // then Update each range with the step size it returned.
  S BeginStep() {
    ++step_;
    const double t = static_cast<double>(step_);
    return static_cast<S>(options_.learning_rate * std::sqrt(1 - std::pow(options_.beta2, t)) /
                          (1 - std::pow(options_.beta1, t)));
  }
  // Updates params[0, count) with grad[0, count), using this state's elements [offset, offset +
  // count).
  void Update(S* params, const S* grad, int offset, int count, S lr_t) {
    const S b1 = static_cast<S>(options_.beta1), b2 = static_cast<S>(options_.beta2);
    const S eps = static_cast<S>(options_.epsilon);
    Eigen::Map<VecX<S>> p(params, count);
    Eigen::Map<const VecX<S>> g(grad, count);
    auto m = m_.segment(offset, count);
    auto v = v_.segment(offset, count);
    m = b1 * m + (S(1) - b1) * g;
    v = b2 * v + (S(1) - b2) * g.cwiseAbs2();
    p.array() -= lr_t * m.array() / (v.array().sqrt() + eps);
  }

  int size() const { return static_cast<int>(m_.size()); }
  int64_t step() const { return step_; }
  const VecX<S>& m() const { return m_; }
  const VecX<S>& v() const { return v_; }
  const AdamOptions& options() const { return options_; }
  void set_options(const AdamOptions& options) { options_ = options; }

  // Restores a saved state. REQUIRES: m.size() == v.size() == size().
  void Restore(int64_t step, const VecX<S>& m, const VecX<S>& v) {
    step_ = step;
    m_ = m;
    v_ = v;
  }

 private:
  AdamOptions options_;
  int64_t step_ = 0;
  VecX<S> m_, v_;
};

}  // namespace glean::models

#endif  // GLEAN_MODELS_ADAM_H_
