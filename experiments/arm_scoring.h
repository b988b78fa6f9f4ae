// How the arm experiment scores a trajectory against its demonstration, turns a plan into
// commands the simulator accepts and records an episode; shared by the open and the closed loop.
#ifndef GLEAN_EXPERIMENTS_ARM_SCORING_H_
#define GLEAN_EXPERIMENTS_ARM_SCORING_H_

#include <vector>

#include "client/planner_client.h"
#include "client/simulator_client.h"
#include "experiments/arm_runs.h"
#include "models/eigen_types.h"

namespace glean::experiments {

struct TrajectoryScore {
  double rmse = 0;  // sensory dims 8-16 rescaled to [0, 1] by the codec range, every step
  double gd = 0;    // squared error at the last step, same dims and scale
};

// `trajectory` (a plan or the executed frames, [T, 17] raw) against the demonstration `truth`.
TrajectoryScore ScoreTrajectory(const client::ModelInfo& m, const client::Trajectory& trajectory,
                                const models::Trajectory& truth);

// The command dims of every row of `plan` clamped into the simulator's joint and gripper limits,
// as a controller would; returns how many values moved.
int ClampCommands(const client::SimulatorInfo& sim, client::Trajectory* plan);

// The episode's outcome into `run`: success, placement error, failure kinds, perturbations
// applied or not, late frames.
void RecordEpisode(const client::EpisodeReport& report, ArmRun* run);

// The q-quantile (0..1) of `values` by the nearest rank; 0 for none.
double Quantile(std::vector<double> values, double q);

}  // namespace glean::experiments

#endif  // GLEAN_EXPERIMENTS_ARM_SCORING_H_
