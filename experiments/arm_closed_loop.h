// The arm experiment's closed loop (--closed_loop): a control session on glean-server drives a
// stepped episode in glean-sim frame by frame, and the session's first plan is also executed
// open loop, so one job measures both.
#ifndef GLEAN_EXPERIMENTS_ARM_CLOSED_LOOP_H_
#define GLEAN_EXPERIMENTS_ARM_CLOSED_LOOP_H_

#include <vector>

#include "absl/status/statusor.h"
#include "experiments/arm_experiment.h"
#include "experiments/arm_job.h"
#include "experiments/arm_look_ahead.h"
#include "experiments/arm_runs.h"

namespace glean::experiments {

// The job's open run, then its closed run. Run 0 keeps the open run's trajectories as the open
// loop does, and (for the first tests) the closed run's executed frames and step plans. Errors
// name the model, test and run.
absl::StatusOr<std::vector<ArmRun>> RunClosedLoopJob(const ArmExperiment& ex,
                                                     const ArmDaemons& daemons,
                                                     const ArmTestCase& test, const ArmJob& job);

}  // namespace glean::experiments

#endif  // GLEAN_EXPERIMENTS_ARM_CLOSED_LOOP_H_
