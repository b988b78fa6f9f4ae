#include "sim/scene.h"

#include <cmath>
#include <limits>

#include "gtest/gtest.h"
#include "tests/testing/status_testing.h"

namespace glean::sim {
namespace {

using ::glean::testing::HasError;

Scene Sampled(uint64_t seed = 3) {
  absl::StatusOr<Scene> s = SampleScene(ArmModel(), seed, TaskByIndex(1));
  EXPECT_TRUE(s.ok()) << s.status();
  return *s;
}

TEST(SceneTest, SamplingIsReproducibleValidAndKeepsTheLayout) {
  const ArmModel arm;
  const Eigen::Vector2d c = WorkspaceCentreCm(arm);
  for (uint64_t seed = 0; seed < 50; ++seed) {
    const Scene a = Sampled(seed), b = Sampled(seed);
    for (int k = 0; k < 2; ++k) {
      EXPECT_EQ(a.block_xy_cm[k], b.block_xy_cm[k]);
      EXPECT_EQ(a.disc_xy_cm[k], b.disc_xy_cm[k]);
    }
    EXPECT_TRUE(ValidateScene(a).ok());
    EXPECT_EQ(a.task.block, 0);
    EXPECT_EQ(a.task.disc, 1);
    // Block 0 behind the centre, block 1 in front, disc 0 on the left, disc 1 on the right,
    // each within the 2.5 sigma truncation.
    EXPECT_LE((a.block_xy_cm[0] - c - Eigen::Vector2d(kBlockOffsetCm, 0)).cwiseAbs().maxCoeff(),
              7.5);
    EXPECT_LE((a.block_xy_cm[1] - c - Eigen::Vector2d(-kBlockOffsetCm, 0)).cwiseAbs().maxCoeff(),
              7.5);
    EXPECT_LE((a.disc_xy_cm[0] - c - Eigen::Vector2d(0, kDiscOffsetCm)).cwiseAbs().maxCoeff(), 7.5);
    EXPECT_LE((a.disc_xy_cm[1] - c - Eigen::Vector2d(0, -kDiscOffsetCm)).cwiseAbs().maxCoeff(),
              7.5);
  }
  EXPECT_NE(Sampled(1).block_xy_cm[0], Sampled(2).block_xy_cm[0]);
}

TEST(SceneTest, TheSpreadSetsEachCoordinatesScatter) {
  const ArmModel arm;
  const Eigen::Vector2d c = WorkspaceCentreCm(arm);
  const SceneSpread spread{.block_x_cm = 1.2, .block_y_cm = 2.2, .disc_cm = 2.3};
  const Eigen::Vector2d nominal_block[2] = {c + Eigen::Vector2d(kBlockOffsetCm, 0),
                                            c - Eigen::Vector2d(kBlockOffsetCm, 0)};
  const Eigen::Vector2d nominal_disc[2] = {c + Eigen::Vector2d(0, kDiscOffsetCm),
                                           c - Eigen::Vector2d(0, kDiscOffsetCm)};
  // Sums of squared offsets: block x, block y, disc x and y; 2 objects of each per scene.
  double sq[3] = {0, 0, 0};
  constexpr int kScenes = 300;
  for (uint64_t seed = 0; seed < kScenes; ++seed) {
    absl::StatusOr<Scene> s = SampleScene(arm, seed, TaskByIndex(0), spread);
    ASSERT_TRUE(s.ok()) << s.status();
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector2d b = s->block_xy_cm[k] - nominal_block[k];
      const Eigen::Vector2d d = s->disc_xy_cm[k] - nominal_disc[k];
      sq[0] += b.x() * b.x(), sq[1] += b.y() * b.y(), sq[2] += d.squaredNorm() / 2;
    }
  }
  // The truncation at 2.5 sd takes about 4 % off a deviation; 600 draws leave about 3 % noise.
  EXPECT_NEAR(std::sqrt(sq[0] / (2 * kScenes)), 1.2, 0.15);
  EXPECT_NEAR(std::sqrt(sq[1] / (2 * kScenes)), 2.2, 0.25);
  EXPECT_NEAR(std::sqrt(sq[2] / (2 * kScenes)), 2.3, 0.25);
  // With no spread every object sits at its nominal place.
  absl::StatusOr<Scene> still = SampleScene(arm, 5, TaskByIndex(0), SceneSpread{0, 0, 0});
  ASSERT_TRUE(still.ok()) << still.status();
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(still->block_xy_cm[k], nominal_block[k]);
    EXPECT_EQ(still->disc_xy_cm[k], nominal_disc[k]);
  }
}

TEST(SceneTest, BadSpreadsAreNamed) {
  EXPECT_TRUE(
      HasError(SampleScene(ArmModel(), 1, TaskByIndex(0), SceneSpread{.block_y_cm = -1}).status(),
               absl::StatusCode::kInvalidArgument, {"spread.block_y_cm = -1", "[0, 10] cm"}));
  EXPECT_TRUE(HasError(
      ValidateSceneSpread(SceneSpread{.disc_cm = std::numeric_limits<double>::quiet_NaN()}),
      absl::StatusCode::kInvalidArgument, {"spread.disc_cm = nan"}));
  EXPECT_TRUE(ValidateSceneSpread(SceneSpread()).ok());
}

TEST(SceneTest, NonFiniteCoordinatesAreNamed) {
  Scene s = Sampled();
  s.block_xy_cm[1].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(HasError(ValidateScene(s), absl::StatusCode::kInvalidArgument,
                       {"scene.block[1].y_cm = nan", "not a finite number"}));
  s = Sampled();
  s.disc_xy_cm[0].x() = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(
      HasError(ValidateScene(s), absl::StatusCode::kInvalidArgument, {"scene.disc[0].x_cm = inf"}));
}

TEST(SceneTest, ObjectsOffTheTableAreRejected) {
  Scene s = Sampled();
  s.block_xy_cm[0].x() = Table().x_max_cm - 1;
  EXPECT_TRUE(HasError(ValidateScene(s), absl::StatusCode::kInvalidArgument,
                       {"scene.block[0].x_cm", "off the table"}));
  s = Sampled();
  s.disc_xy_cm[1].y() = Table().y_min_cm;
  EXPECT_TRUE(HasError(ValidateScene(s), absl::StatusCode::kInvalidArgument,
                       {"scene.disc[1].y_cm", "off the table"}));
}

TEST(SceneTest, OverlappingObjectsAreRejected) {
  Scene s = Sampled();
  s.block_xy_cm[1] = s.block_xy_cm[0] + Eigen::Vector2d(4.9, 1);
  EXPECT_TRUE(HasError(ValidateScene(s), absl::StatusCode::kInvalidArgument,
                       {"scene.block[1]", "overlaps scene.block[0]"}));
  s = Sampled();
  s.disc_xy_cm[1] = s.disc_xy_cm[0] + Eigen::Vector2d(0, 4);
  EXPECT_TRUE(HasError(ValidateScene(s), absl::StatusCode::kInvalidArgument,
                       {"scene.disc[1]", "overlaps scene.disc[0]"}));
  s = Sampled();
  s.disc_xy_cm[0] = s.block_xy_cm[1] + Eigen::Vector2d(4.5, 0);  // 0.5 cm into the footprint
  EXPECT_TRUE(HasError(ValidateScene(s), absl::StatusCode::kInvalidArgument,
                       {"scene.block[1]", "overlaps scene.disc[0]"}));
  s.disc_xy_cm[0] = s.block_xy_cm[1] + Eigen::Vector2d(5.1, 0);  // just clear
  EXPECT_TRUE(ValidateScene(s).ok()) << ValidateScene(s);
}

TEST(SceneTest, TaskMustNameABlockAndADisc) {
  Scene s = Sampled();
  s.task = Task{2, 0};
  EXPECT_TRUE(
      HasError(ValidateScene(s), absl::StatusCode::kInvalidArgument, {"scene.task.block = 2"}));
  s.task = Task{0, -1};
  EXPECT_TRUE(
      HasError(ValidateScene(s), absl::StatusCode::kInvalidArgument, {"scene.task.disc = -1"}));
  s.task = Task{};
  EXPECT_TRUE(ValidateScene(s).ok());
}

TEST(SceneTest, FootprintOverlapIsThePapersCriterion) {
  const Eigen::Vector2d block(50, 50);
  EXPECT_TRUE(FootprintOverlapsDisc(block, 0, block + Eigen::Vector2d(4.9, 0)));
  EXPECT_FALSE(FootprintOverlapsDisc(block, 0, block + Eigen::Vector2d(5.1, 0)));
  // Diagonal: the corner reaches 2.5 * sqrt(2) = 3.54 cm, plus the disc radius 2.5.
  EXPECT_TRUE(FootprintOverlapsDisc(block, 0, block + Eigen::Vector2d(4.2, 4.2)));
  EXPECT_FALSE(FootprintOverlapsDisc(block, 0, block + Eigen::Vector2d(4.4, 4.4)));
  // Rotated by 45 deg, the corner points along x.
  EXPECT_TRUE(FootprintOverlapsDisc(block, M_PI / 4, block + Eigen::Vector2d(5.9, 0)));
}

}  // namespace
}  // namespace glean::sim
