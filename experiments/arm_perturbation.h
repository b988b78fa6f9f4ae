// The arm experiment's disturbances (--perturb): the moved-block test (FRAME:CM: which block
// moves, which way and when) and actuation noise (joints:DEG: Gaussian noise on every joint
// command the arm executes, seeded per job).
#ifndef GLEAN_EXPERIMENTS_ARM_PERTURBATION_H_
#define GLEAN_EXPERIMENTS_ARM_PERTURBATION_H_

#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "client/simulator_client.h"

namespace glean::experiments {

struct PerturbSpec {
  int frame = 0;  // 0: none
  double cm = 0;
  double joint_noise_deg = 0;  // sd per joint and frame; 0: none
};

// Comma-separated items: "8:3" (frame 8, 3 cm), "joints:1" (1 deg of joint noise), both
// ("8:3,joints:1"); "" or "0:0": none. The error names the flag and the value.
absl::StatusOr<PerturbSpec> ParsePerturb(absl::string_view text);

// The scene's task block moved `spec.cm` along y, away from the other block (+y when they share
// a y), or the other way when that would put the block's footprint off the table; nothing for
// spec.frame 0 or a scene without a task. The same for every model and run of a test.
std::vector<client::Perturbation> TaskBlockPerturbations(const PerturbSpec& spec,
                                                         const client::SimScene& scene,
                                                         const client::SimulatorInfo& sim);

// The actuation noise of a job (test, run) on frame `frame`'s command of joint `joint`, deg:
// Gaussian with sd spec.joint_noise_deg, none on frame 0; the same in the job's open and closed
// run, for every model.
double JointNoiseDeg(const PerturbSpec& spec, int test, int run, int frame, int joint);

// Adds it to the joint dims (0..6) of `commands` rows 1.. ([frames, 17]; row r is frame
// first_frame + r).
void AddJointNoise(const PerturbSpec& spec, int test, int run, int first_frame,
                   client::Trajectory* commands);

}  // namespace glean::experiments

#endif  // GLEAN_EXPERIMENTS_ARM_PERTURBATION_H_
