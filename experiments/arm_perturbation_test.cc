#include "experiments/arm_perturbation.h"

#include <cmath>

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

TEST(ArmPerturbationTest, ParsesJointNoiseAloneOrWithAMove) {
  absl::StatusOr<PerturbSpec> noise = ParsePerturb("joints:1");
  ASSERT_TRUE(noise.ok()) << noise.status();
  EXPECT_EQ(noise->frame, 0);
  EXPECT_EQ(noise->joint_noise_deg, 1);
  absl::StatusOr<PerturbSpec> both = ParsePerturb("8:3,joints:0.5");
  ASSERT_TRUE(both.ok()) << both.status();
  EXPECT_EQ(both->frame, 8);
  EXPECT_EQ(both->cm, 3);
  EXPECT_EQ(both->joint_noise_deg, 0.5);
  for (const char* bad : {"joints:", "joints:-1", "joints:11", "joints:nan", "joints:1,joints:2",
                          "8:3,9:3", "8:3,", "knees:1"}) {
    absl::StatusOr<PerturbSpec> refused = ParsePerturb(bad);
    EXPECT_FALSE(refused.ok()) << bad;
    EXPECT_TRUE(absl::StrContains(refused.status().message(), "joints:DEG")) << refused.status();
  }
}

TEST(ArmPerturbationTest, JointNoiseIsSeededPerJobAndHasTheAskedSpread) {
  PerturbSpec spec;
  spec.joint_noise_deg = 1;
  // The same job draws the same noise; another test or run, other noise; frame 0 none.
  EXPECT_EQ(JointNoiseDeg(spec, 3, 1, 10, 2), JointNoiseDeg(spec, 3, 1, 10, 2));
  EXPECT_NE(JointNoiseDeg(spec, 3, 1, 10, 2), JointNoiseDeg(spec, 3, 2, 10, 2));
  EXPECT_NE(JointNoiseDeg(spec, 3, 1, 10, 2), JointNoiseDeg(spec, 4, 1, 10, 2));
  EXPECT_EQ(JointNoiseDeg(spec, 3, 1, 0, 2), 0);
  EXPECT_EQ(JointNoiseDeg(PerturbSpec{}, 3, 1, 10, 2), 0);
  double sum = 0, sum2 = 0;
  int n = 0;
  for (int frame = 1; frame < 80; ++frame) {
    for (int j = 0; j < 7; ++j) {
      const double x = JointNoiseDeg(spec, 0, 0, frame, j);
      sum += x, sum2 += x * x, ++n;
    }
  }
  EXPECT_NEAR(sum / n, 0, 0.15);
  EXPECT_NEAR(std::sqrt(sum2 / n), 1, 0.1);
  // Added to the joint dims only, from the given first frame on.
  client::Trajectory t;
  t.names.assign(17, "d");
  t.steps = 2;
  t.values.assign(34, 10.0);
  AddJointNoise(spec, 0, 0, 5, &t);
  EXPECT_EQ(t.at(0, 0), 10 + JointNoiseDeg(spec, 0, 0, 5, 0));
  EXPECT_EQ(t.at(1, 6), 10 + JointNoiseDeg(spec, 0, 0, 6, 6));
  EXPECT_EQ(t.at(1, 7), 10.0);  // the gripper
  EXPECT_EQ(t.at(1, 16), 10.0);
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
