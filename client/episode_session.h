// A stepped episode on glean-sim, for a controller in the loop (Simulator::StartEpisode opens
// one): Step sends the commands of the next frame and returns that frame as observed; Finish
// returns the same report as Simulator::ExecutePlan. No gRPC or protobuf types appear here.
#ifndef GLEAN_CLIENT_EPISODE_SESSION_H_
#define GLEAN_CLIENT_EPISODE_SESSION_H_

#include <memory>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "client/simulator_client.h"

namespace glean::client {

// What glean-sim does with a step that would press the gripper, or a held block, down onto a
// block's top (sim/README.md): kSlide lets a graze slide over it, kStall stalls the arm there.
enum class ContactRule { kServerDefault, kSlide, kStall };

struct EpisodeSettings {
  // The commands of frame 0 (8 values: joint_0..joint_6 in deg, gripper 0 closed .. 100 open);
  // empty: the home pose, gripper open.
  std::vector<double> first_command;
  int frames = 0;               // 0: glean-sim's default (80)
  double frame_duration_s = 0;  // 0: glean-sim's default (0.1 s)
  bool record_frames = false;   // the report carries every observed frame
  std::vector<Perturbation> perturbations;
  ContactRule contact_rule = ContactRule::kServerDefault;
  absl::Duration deadline = absl::ZeroDuration();  // the whole episode's; 0: the connection's
};

// One observed frame: the 17-dim layout (SimulatorInfo::dim_names).
struct ObservedFrame {
  int frame = 0;
  std::vector<double> values;
  double simulated_time_s = 0;
  bool late = false;  // --real_time: this frame's command came after its time
};

// One open episode. Not thread-safe: one controller steps it. Destroying an unfinished session
// cancels the episode.
class EpisodeSession {
 public:
  ~EpisodeSession();
  EpisodeSession(const EpisodeSession&) = delete;
  EpisodeSession& operator=(const EpisodeSession&) = delete;

  // Frame 0, or the frame the last Step returned.
  const ObservedFrame& last_frame() const { return last_; }

  // `commands`: the 8 commanded values of frame last_frame().frame + 1. An error (bad
  // commands, a step past the last frame, the daemon gone) ends the episode; so does a Step
  // after Finish or Cancel (INVALID_ARGUMENT).
  absl::StatusOr<ObservedFrame> Step(const std::vector<double>& commands);
  // Ends the episode and returns its report.
  absl::StatusOr<EpisodeReport> Finish();
  // Ends the episode at once; glean-sim frees it. Idempotent.
  void Cancel();

 private:
  friend class Simulator;
  struct Impl;
  explicit EpisodeSession(std::unique_ptr<Impl> impl);
  // Ends the stream and returns its status (once the stream has failed).
  absl::Status Close();

  std::unique_ptr<Impl> impl_;
  ObservedFrame last_;
};

}  // namespace glean::client

#endif  // GLEAN_CLIENT_EPISODE_SESSION_H_
