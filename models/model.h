// A trained model as the rest of the system holds it: architecture, weights, the trained A and
// where it came from. The file form is models/io/model_file.h.
#ifndef GLEAN_MODELS_MODEL_H_
#define GLEAN_MODELS_MODEL_H_

#include <cstdint>
#include <string>
#include <vector>

#include "models/eigen_types.h"
#include "models/network_spec.h"

namespace glean::models {

// What a plan gets for the options it leaves unset; step_iterations is online planning's, for
// every control step after the first (OnlinePlanOptions::step_iterations).
struct PlanDefaults {
  int iterations = 500;
  double rate = 0.05;
  int candidates = 60;
  int step_iterations = 20;
  // A warm-started plan's, where the request leaves them 0 (0: the cold ones above); a model
  // with warm_iterations set starts its control sessions warm by default (WarmStartsByDefault).
  int warm_candidates = 0;
  int warm_iterations = 0;
};

// Set when a meta-prior sweep chose the model (`glean sweep --install`); empty id otherwise.
struct SweepOrigin {
  std::string sweep_id;
  int trial = 0;
  std::string grid, criterion, why;
  bool refit = false;  // the winner's setting trained again on all the sweep's data
};

struct Provenance {
  int64_t epochs = 0;
  uint64_t seed = 0;
  double final_reconstruction = 0;  // REC / T, test form
  std::vector<double> final_kld;    // per layer, weighted complexity / T
  std::string dataset_path;
  std::string dataset_digest;
  std::string config_text;
  double wall_time_s = 0;
  std::string glean_version;
  SweepOrigin sweep;
};

// Immutable once built; shared read-only between threads (e.g. as shared_ptr<const Model>).
struct Model {
  std::string name;
  ModelKind kind = ModelKind::kGlean;  // the file names it "glean", "fm" or "si"
  NetworkSpec spec;
  std::vector<float> weights;  // ParamLayout order (FM, SI: AutoregressiveLayout order)
  int sequences = 0;           // trained sequences
  std::vector<MatR<float>> a;  // per layer [T * sequences, 2 Z_l], row k * sequences + n
                               // (SI: [sequences, 2 Z_l], the initial latent; FM: none)
  PlanDefaults plan_defaults;
  Provenance provenance;
};

}  // namespace glean::models

#endif  // GLEAN_MODELS_MODEL_H_
