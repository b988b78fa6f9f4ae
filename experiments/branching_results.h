// What the 2D experiment measures per model, shared by the runner and the report.
#ifndef GLEAN_EXPERIMENTS_BRANCHING_RESULTS_H_
#define GLEAN_EXPERIMENTS_BRANCHING_RESULTS_H_

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "experiments/paper_values.h"
#include "models/eigen_types.h"

namespace glean::experiments {

struct MeanSd {
  double mean = 0, sd = 0;
};

inline MeanSd Stats(const std::vector<double>& v) {
  MeanSd s;
  if (v.empty()) return s;
  for (double x : v) s.mean += x;
  s.mean /= v.size();
  for (double x : v) s.sd += (x - s.mean) * (x - s.mean);
  s.sd = std::sqrt(s.sd / v.size());
  return s;
}

// Per model, everything the tables and plots need.
struct ModelResults {
  std::string name, path;
  MetaPriorSetting setting = MetaPriorSetting::kOther;  // the paper's, by the model's meta-prior
  int64_t epochs = 0;
  uint64_t train_seed = 0;
  std::string digest;
  std::vector<double> prior_left, prior_right, target_left, target_right;  // per run, %
  std::vector<models::Trajectory> prior_plot, target_plot;                 // run 0
  models::MatR<double> target_kld_mean, target_kld_sd;                     // [T, L], run 0
  // Per run, averaged over the test sequences.
  std::vector<double> rmse, gd_raw, gd_decoded, kld_sum, kld_mean;
  std::vector<models::Trajectory> plans;         // run 0, per test sequence
  std::vector<models::Trajectory> center_plans;  // run 0, per centre sequence
  std::vector<double> center_rmse, center_gd;
};

}  // namespace glean::experiments

#endif  // GLEAN_EXPERIMENTS_BRANCHING_RESULTS_H_
