// The architecture of a PV-RNN (pvrnn-reference.md sec. 2) and the layout of its weights.
#ifndef GLEAN_MODELS_NETWORK_SPEC_H_
#define GLEAN_MODELS_NETWORK_SPEC_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "models/codec.h"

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

  // Every count positive and bounded, tau >= 1 and finite, w >= 0, the codec valid; for FM no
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
  int size() const { return rows * cols; }
};

// The tensors of a flat weight vector in the order they were added, each right after the one
// before; what every layout is built from. A value type.
class TensorSlots {
 public:
  // Appends a [rows, cols] tensor; returns its slot index.
  int Add(std::string name, int rows, int cols);
  const std::vector<TensorSlot>& slots() const { return slots_; }
  int total() const { return total_; }

 private:
  std::vector<TensorSlot> slots_;
  int total_ = 0;
};

// Where each weight tensor sits in the flat vector, in the reference order
// (per layer: Wz bz Wcl bcl [Whl bhl] Wh bh Wpm bpm Wps bps; then Wout bout).
class ParamLayout {
 public:
  explicit ParamLayout(const NetworkSpec& spec);

  struct Layer {
    int Wz, bz, Wcl, bcl, Whl = -1, bhl = -1, Wh, bh, Wpm, bpm, Wps, bps;  // slot indices
  };
  const std::vector<TensorSlot>& slots() const { return tensors_.slots(); }
  const Layer& layer(int l) const { return layers_[l]; }
  int Wout() const { return w_out_; }
  int bout() const { return b_out_; }
  int total() const { return tensors_.total(); }

 private:
  TensorSlots tensors_;
  std::vector<Layer> layers_;
  int w_out_ = 0, b_out_ = 0;
};

}  // namespace glean::models

#endif  // GLEAN_MODELS_NETWORK_SPEC_H_
