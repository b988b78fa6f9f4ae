// One job of the arm experiment (a model, a test, a seed) and the daemons it runs against; the
// open-loop job (arm_experiment.cc) and the closed-loop one (arm_closed_loop.h) share them.
#ifndef GLEAN_EXPERIMENTS_ARM_JOB_H_
#define GLEAN_EXPERIMENTS_ARM_JOB_H_

#include <memory>

#include "absl/status/status.h"
#include "client/planner_client.h"
#include "client/simulator_client.h"

namespace glean::experiments {

struct ArmJob {
  const client::ModelInfo* model;
  int test;
  int run;  // the plan's seed
};

// The servers an experiment talks to, and what the simulator says of itself. The clients are
// thread-safe; the jobs share them.
struct ArmDaemons {
  std::unique_ptr<client::Planner> planner;
  std::unique_ptr<client::Simulator> sim;
  client::SimulatorInfo sim_info;
};

// `status` with the job's model, test and run before its message.
absl::Status JobError(const ArmJob& job, const absl::Status& status);

}  // namespace glean::experiments

#endif  // GLEAN_EXPERIMENTS_ARM_JOB_H_
