// What an executed episode reports: where the blocks ended, how far from the discs, whether the
// task succeeded (the paper's criterion: the block's footprint overlaps the disc), the grasps and
// releases, and the failures by name.
#ifndef GLEAN_SIM_REPORT_H_
#define GLEAN_SIM_REPORT_H_

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "sim/arm_frame.h"
#include "sim/scene.h"
#include "sim/simulation.h"

namespace glean::sim {

enum class FailureKind {
  kHitTable,     // the arm was driven into the table (it stalled against it)
  kHitBlock,     // the arm was driven down onto a block (it stalled on it)
  kKnockedOver,  // a block ended tilted more than 20 deg
  kDropped,      // a held block was released more than 1.5 cm above the table
  kOffTable,     // a block fell off the table
  kDisturbed,    // a block that was never grasped was pushed more than 1.5 cm
  kNoGrasp,      // nothing was grasped
  kWrongBlock,   // the task's block was not grasped, the other one was
  kUnstable,     // a block's state became insane and was restored (should never happen)
};
const char* FailureName(FailureKind kind);

struct Failure {
  FailureKind kind;
  int frame = -1;  // plan frame when it happened; == frames for after the plan; -1 at the end
  int block = -1;
  std::string description;
};

struct BlockOutcome {
  Eigen::Vector3d position_cm = Eigen::Vector3d::Zero();  // final centre
  double tilt_deg = 0;  // of the face nearest to up, from vertical
  double yaw_deg = 0;   // about z, in (-45, 45]
  int nearest_disc = -1;
  double placement_error_cm = 0;  // XY distance from the centre to the nearest disc's centre
  bool on_disc = false;           // footprint overlaps the nearest disc and the block is upright
  bool upright_on_table = false;
};

struct GraspRecord {
  int frame = 0;
  int block = -1;
  Eigen::Vector3d offset_cm = Eigen::Vector3d::Zero();  // block centre in the gripper frame
};

struct ReleaseRecord {
  int frame = 0;
  int block = -1;
  double height_above_table_cm = 0;
};

// What became of one scripted perturbation (EpisodeOptions::perturbations).
struct PerturbationRecord {
  int frame = 0;
  int block = -1;
  double dx_cm = 0, dy_cm = 0;
  bool applied = false;
  std::string not_applied_because;  // empty when applied
};

// A value type.
struct EpisodeReport {
  Task task;
  bool success = false;
  // Task given: the task's block to the task's disc; otherwise the smallest of the blocks'
  // placement errors.
  double placement_error_cm = 0;
  std::array<BlockOutcome, kBlocks> blocks;
  std::vector<GraspRecord> grasps;
  std::vector<ReleaseRecord> releases;
  std::vector<Failure> failures;
  std::vector<PerturbationRecord> perturbations;  // in the order they were due
  FrameMatrix frames;  // every executed frame (17 dims) when asked for, else empty
  double simulated_time_s = 0;
  int64_t physics_steps = 0;
  int64_t solver_messages = 0;  // ODE's "LCP internal error" and the like; not failures
};

// Scores the simulation's present state against the scene (a perturbed episode passes the scene
// with its blocks where the applied perturbations put them, so a moved block is not "disturbed").
// `frame_duration_s` and `plan_frames` turn event times into frame numbers.
EpisodeReport ScoreEpisode(const Scene& scene, const Simulation& sim, double frame_duration_s,
                           int plan_frames);

// A multi-line text of every field, doubles printed exactly (%.17g): equal reports give equal
// texts.
std::string ReportToText(const EpisodeReport& report);

}  // namespace glean::sim

#endif  // GLEAN_SIM_REPORT_H_
