#include "experiments/arm_perturbation.h"

#include "absl/strings/match.h"
#include "gtest/gtest.h"

namespace glean::experiments {
namespace {

client::SimulatorInfo Table() {
  client::SimulatorInfo sim;
  sim.table_x_min_cm = 20, sim.table_x_max_cm = 50;
  sim.table_y_min_cm = -15, sim.table_y_max_cm = 15;
  sim.block_size_cm = 5;
  return sim;
}

client::SimScene Scene(double task_y, double other_y) {
  client::SimScene scene;
  scene.blocks_cm = {{35, other_y}, {30, task_y}};
  scene.discs_cm = {{40, 0}, {25, 0}};
  scene.task_block = 1;
  scene.task_disc = 0;
  return scene;
}

TEST(ArmPerturbationTest, ParsesFrameAndCentimetres) {
  absl::StatusOr<PerturbSpec> spec = ParsePerturb("8:3");
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(spec->frame, 8);
  EXPECT_EQ(spec->cm, 3);
  EXPECT_EQ(ParsePerturb("")->frame, 0);
  for (const char* bad : {"8", "8:", "x:3", "8:-1", "-2:3", "8:3:1", "8:nan"}) {
    absl::StatusOr<PerturbSpec> refused = ParsePerturb(bad);
    EXPECT_FALSE(refused.ok()) << bad;
    EXPECT_TRUE(absl::StrContains(refused.status().message(), "perturb = '")) << refused.status();
  }
}

TEST(ArmPerturbationTest, TaskBlockMovesAwayFromTheOtherBlockAndStaysOnTheTable) {
  const PerturbSpec spec{8, 3};
  // Above the other block: +y.
  std::vector<client::Perturbation> p = TaskBlockPerturbations(spec, Scene(4, -6), Table());
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].frame, 8);
  EXPECT_EQ(p[0].block, 1);
  EXPECT_EQ(p[0].dx_cm, 0);
  EXPECT_EQ(p[0].dy_cm, 3);
  // Below it: -y.
  EXPECT_EQ(TaskBlockPerturbations(spec, Scene(-4, 6), Table())[0].dy_cm, -3);
  // Away would put the footprint past y = 15: towards it instead.
  EXPECT_EQ(TaskBlockPerturbations(spec, Scene(11, 0), Table())[0].dy_cm, -3);
  // No perturbation asked, or no task block: none.
  EXPECT_TRUE(TaskBlockPerturbations(PerturbSpec{}, Scene(4, -6), Table()).empty());
  client::SimScene no_task = Scene(4, -6);
  no_task.task_block = -1;
  EXPECT_TRUE(TaskBlockPerturbations(spec, no_task, Table()).empty());
}

}  // namespace
}  // namespace glean::experiments
