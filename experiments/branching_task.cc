#include "experiments/branching_task.h"

namespace glean::experiments {

BranchingGoal ClassifyBranchingGoal(const models::Trajectory& t) {
  const double x = t(t.rows() - 1, 0), y = t(t.rows() - 1, 1);
  if (x < 0.5 && y > 0.5) return BranchingGoal::kLeft;
  if (x >= 0.5 && y <= 0.5) return BranchingGoal::kRight;
  return BranchingGoal::kNeither;
}

GoalSplit CountGoals(const std::vector<models::Trajectory>& trajectories) {
  GoalSplit s;
  for (const auto& t : trajectories) {
    switch (ClassifyBranchingGoal(t)) {
      case BranchingGoal::kLeft:
        ++s.left;
        break;
      case BranchingGoal::kRight:
        ++s.right;
        break;
      case BranchingGoal::kNeither:
        ++s.neither;
        break;
    }
  }
  return s;
}

}  // namespace glean::experiments
