// The C++ client of glean-sim: its description, plan execution and demonstrations, with
// deadlines and retries. No gRPC or protobuf types appear here.
#ifndef GLEAN_CLIENT_SIMULATOR_CLIENT_H_
#define GLEAN_CLIENT_SIMULATOR_CLIENT_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "client/planner_client.h"

namespace glean::client {

struct JointInfo {
  std::string name;
  double min_deg = 0;
  double max_deg = 0;
  double max_speed_deg_s = 0;
  double max_torque_nm = 0;
};

struct SimulatorInfo {
  int frames = 0;
  double frame_duration_s = 0;
  double physics_dt_s = 0;
  std::vector<std::string> dim_names;
  std::vector<std::string> dim_units;
  std::vector<int> command_dims;
  std::vector<int> goal_dims;
  std::vector<JointInfo> joints;
  double gripper_min = 0;
  double gripper_max = 0;
  double table_x_min_cm = 0, table_x_max_cm = 0, table_y_min_cm = 0, table_y_max_cm = 0;
  double table_top_z_cm = 0;
  double block_size_cm = 0;
  double disc_diameter_cm = 0;
  std::vector<double> home_frame;
};

// Two blocks and two discs (x, y in cm); the task (block onto disc) is optional.
struct SimScene {
  std::vector<std::pair<double, double>> blocks_cm;
  std::vector<std::pair<double, double>> discs_cm;
  int task_block = -1;  // -1: no task
  int task_disc = -1;
};

struct BlockOutcome {
  double x_cm = 0, y_cm = 0, z_cm = 0;
  double tilt_deg = 0;
  int nearest_disc = -1;
  double placement_error_cm = 0;
  bool on_disc = false;
};

struct GraspEvent {
  int frame = 0;
  int block = -1;
  double offset_x_cm = 0, offset_y_cm = 0, offset_z_cm = 0;  // block centre in the gripper frame
};

struct EpisodeFailure {
  std::string kind;  // "hit_table", "knocked_over", "dropped", ...
  int frame = -1;
  int block = -1;
  std::string description;
};

// Move block `block` (0 or 1) by (dx_cm, dy_cm) on the table just before frame `frame` is
// observed; only before the block is grasped (otherwise the report says it was not applied).
struct Perturbation {
  int frame = 0;
  int block = 0;
  double dx_cm = 0, dy_cm = 0;
};

struct PerturbationOutcome {
  Perturbation perturbation;
  bool applied = false;
  std::string not_applied_because;
};

struct EpisodeReport {
  bool success = false;
  double placement_error_cm = 0;
  std::vector<BlockOutcome> blocks;
  std::vector<GraspEvent> grasps;
  std::vector<EpisodeFailure> failures;
  Trajectory frames;  // only when asked for
  std::vector<PerturbationOutcome> perturbations;
  int late_steps = 0;  // stepped episodes on a --real_time glean-sim: commands that came late
  double simulated_time_s = 0;
  double wall_time_s = 0;
};

struct SimDemonstration {
  int index = 0;
  SimScene scene;
  Trajectory trajectory;
  int grasp_frame = -1;
  int last_moving_frame = -1;
  EpisodeReport report;
};

class EpisodeSession;  // client/episode_session.h
struct EpisodeSettings;

// A connection to one glean-sim. Thread-safe.
class Simulator {
 public:
  static absl::StatusOr<std::unique_ptr<Simulator>> Connect(const std::string& target,
                                                            const ConnectionOptions& options = {});
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  absl::StatusOr<SimulatorInfo> Describe();
  // `plan` is [frames, 17] in raw units. A failed task is a report; errors are bad input.
  absl::StatusOr<EpisodeReport> ExecutePlan(const SimScene& scene, const Trajectory& plan,
                                            bool record_frames = false,
                                            const std::vector<Perturbation>& perturbations = {});
  // Opens a stepped episode in `scene` (client/episode_session.h, which defines both); frame 0
  // is then observed. Errors: bad scene or settings, RESOURCE_EXHAUSTED (--max_episodes open),
  // UNAVAILABLE.
  absl::StatusOr<std::unique_ptr<EpisodeSession>> StartEpisode(const SimScene& scene,
                                                               const EpisodeSettings& settings);
  // Streams `count` demonstrations for scenes drawn from `seed`; `on_demonstration` is called
  // for each as it arrives. Return false from it to stop (the call then returns CANCELLED).
  absl::Status GenerateDemonstrations(
      int count, uint64_t seed,
      const std::function<bool(const SimDemonstration&)>& on_demonstration);

 private:
  struct Impl;  // client/internal/sim_convert.h
  explicit Simulator(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace glean::client

#endif  // GLEAN_CLIENT_SIMULATOR_CLIENT_H_
