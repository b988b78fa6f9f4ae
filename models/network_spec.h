// The architecture of a PV-RNN (docs/numerics.md sec. 2) and the layout of its weights.
#ifndef GLEAN_MODELS_NETWORK_SPEC_H_
#define GLEAN_MODELS_NETWORK_SPEC_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "models/codec.h"
#include "models/eigen_types.h"

namespace glean::models {

// The three models of the paper's arm experiment (sec. 3.3): GLean's PV-RNN, the forward model
// FM (no z; the current frame in, the next frame out) and the stochastic-initial-state model SI
// (z only at the first step, |z^l| = |d^l|). Their files name them "glean", "fm" and "si".
enum class ModelKind { kGlean, kFm, kSi };

const char* ModelKindName(ModelKind kind);
// "glean", "fm" or "si"; the error names `field` and the value.
absl::StatusOr<ModelKind> ParseModelKind(absl::string_view name, absl::string_view field);

// One MTRNN layer. Layer index 0 here is the paper's layer 1, the fastest.
struct LayerSpec {
  int neurons = 0;  // |d^l|
  int z_units = 0;  // |z^l|: PV-RNN >= 1 at every step; FM 0; SI |d^l| at the first step only
  double tau = 1;   // time constant
  double w = 0;     // meta-prior for steps k >= 1 (PV-RNN only; 0 for FM and SI)
};

struct NetworkSpec {
  std::vector<LayerSpec> layers;
  double w_init = 0;  // w_I, the meta-prior at k = 0 (PV-RNN and SI; 0 for FM)
  int timesteps = 0;  // T
  Codec codec;
  std::vector<int> goal_dims;  // raw dims a goal gives; empty means all

  int num_layers() const { return static_cast<int>(layers.size()); }
  int total_neurons() const;  // sum of |d^l|, the width of the stacked state
  int neuron_offset(int l) const;
  int max_z() const;
  // The number of weights of a model of `kind`, in 64 bits; exact for a spec whose counts
  // Validate bounds.
  int64_t ParameterCount(ModelKind kind) const;

  // Every count positive and bounded (models/input_limits.h), the weights at most
  // kMaxParameters, tau >= 1 and finite, w >= 0, the codec valid; for FM no
  // z units, meta-priors or w_I and goal dims that leave some dims as motor inputs; for SI
  // z_units = neurons and no meta-priors. The error names the field and the value.
  absl::Status Validate(ModelKind kind = ModelKind::kGlean) const;
};

// One named weight tensor inside the flat parameter vector; [rows, cols] row-major, i.e. the
// reference's [in, out] kernel layout. A bias is [1, cols].
struct TensorSlot {
  std::string name;
  int rows = 0;
  int cols = 0;
  int offset = 0;
  int64_t size() const { return int64_t{rows} * cols; }
};

// Where each weight tensor sits in a flat weight vector: the tensors in the order they were
// added, each right after the one before, [rows, cols] row-major (the reference's [in, out]
// kernel layout). The base of every model family's layout, which adds its tensors in its file
// order; it holds the MTRNN's per-layer tensors and the output layer that all families share. A
// value type.
class WeightLayout {
 public:
  // Slot indices of one layer's tensors; -1 where the layer has none.
  struct Layer {
    int Wz = -1, bz = -1;                        // latent input (PV-RNN; SI at the first step)
    int Wcl = -1, bcl = -1, Whl = -1, bhl = -1;  // recurrence, and from the layer above
    int Wh = -1, bh = -1;
    int Wpm = -1, bpm = -1, Wps = -1, bps = -1;  // the prior (PV-RNN only)
  };

  const std::vector<TensorSlot>& slots() const { return slots_; }
  const Layer& layer(int l) const { return layers_[l]; }
  int Wout() const { return w_out_; }
  int bout() const { return b_out_; }
  int total() const { return total_; }

 protected:
  // Appends a [rows, cols] tensor; returns its slot index.
  int Add(std::string name, int rows, int cols);
  // Layer l's latent input Wz bz, [z_units, neurons] and [1, neurons].
  void AddLatentInput(const NetworkSpec& spec, int l, Layer* ix);
  // Layer l's recurrence: Wcl bcl [Whl bhl from the layer above] Wh bh.
  void AddRecurrence(const NetworkSpec& spec, int l, Layer* ix);
  // The output layer after the layers: Wout bout.
  void AddOutput(const NetworkSpec& spec);

  std::vector<Layer> layers_;

 private:
  std::vector<TensorSlot> slots_;
  int w_out_ = 0, b_out_ = 0, total_ = 0;
};

// Read-only and writable views of one tensor of a flat weight vector, by its slot in `layout`.
template <typename S>
Eigen::Map<const MatR<S>> WeightTensor(const WeightLayout& layout, const S* flat, int slot) {
  const TensorSlot& t = layout.slots()[slot];
  return Eigen::Map<const MatR<S>>(flat + t.offset, t.rows, t.cols);
}
template <typename S>
Eigen::Map<MatR<S>> WeightTensor(const WeightLayout& layout, S* flat, int slot) {
  const TensorSlot& t = layout.slots()[slot];
  return Eigen::Map<MatR<S>>(flat + t.offset, t.rows, t.cols);
}

// The PV-RNN's layout, in the reference order
// (per layer: Wz bz Wcl bcl [Whl bhl] Wh bh Wpm bpm Wps bps; then Wout bout).
class ParamLayout : public WeightLayout {
 public:
  explicit ParamLayout(const NetworkSpec& spec);
};

}  // namespace glean::models

#endif  // GLEAN_MODELS_NETWORK_SPEC_H_
