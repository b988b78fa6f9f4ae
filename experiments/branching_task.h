// The 2D branching-path task's goal areas (docs/numerics.md sec. 1.5): left means x < 0.5 and
// y > 0.5 at the last step, right means x >= 0.5 and y <= 0.5.
#ifndef GLEAN_EXPERIMENTS_BRANCHING_TASK_H_
#define GLEAN_EXPERIMENTS_BRANCHING_TASK_H_

#include <vector>

#include "models/eigen_types.h"

namespace glean::experiments {

enum class BranchingGoal { kLeft, kRight, kNeither };

BranchingGoal ClassifyBranchingGoal(const models::Trajectory& trajectory);

struct GoalSplit {
  int left = 0, right = 0, neither = 0;
  int total() const { return left + right + neither; }
  double left_percent() const { return total() ? 100.0 * left / total() : 0; }
  double right_percent() const { return total() ? 100.0 * right / total() : 0; }
};

GoalSplit CountGoals(const std::vector<models::Trajectory>& trajectories);

}  // namespace glean::experiments

#endif  // GLEAN_EXPERIMENTS_BRANCHING_TASK_H_
