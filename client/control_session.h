// An online-planning session on glean-server (Planner::StartControl opens one): the server makes
// the first plan from frame 0 and the goal, then each observed frame is answered with the
// replanned commands of the next frame(s) and the step's figures (models/online_planner.h). No
// gRPC or protobuf types appear here.
#ifndef GLEAN_CLIENT_CONTROL_SESSION_H_
#define GLEAN_CLIENT_CONTROL_SESSION_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "client/planner_client.h"

namespace glean::client {

// How the goal frame's weight goes on after the first plan (docs/numerics.md sec. 14).
enum class GoalWeightSchedule {
  kServerDefault,
  kConstant,         // the first plan's goal weight times goal_weight in every later step
  kPerObservedFrame  // that times observed_weight and the observed frames scored
};

// Options left at 0 take the model's defaults (the first plan) or the server's (the steps).
struct ControlSettings {
  std::string model;
  int64_t version = 0;              // 0: the highest
  std::vector<double> first_frame;  // frame 0 as observed, every dim, raw
  std::vector<double> goal;         // the model's goal dims, raw
  // The first plan, made before the robot moves, as a plan's (return_all_candidates is refused).
  // Its hold_frames also hold in every later step until those frames are observed.
  PlanOptions options;
  // Every later step: its iterations (0: the model's plan defaults') and candidates carried on.
  int step_iterations = 0;
  int step_candidates = 0;
  double observed_weight = 0;  // each observed frame's weight against the goal (0: the server's)
  // The goal's weight, a multiple of the first plan's (0: the server's), and how it grows.
  double goal_weight = 0;
  GoalWeightSchedule goal_weight_schedule = GoalWeightSchedule::kServerDefault;
  // The commands are the mean of the last N plans' frames (0: the server's; 1: this plan's).
  int command_smoothing = 0;
  // The plans of later steps decoded with the posterior at its mean (unset: the server's).
  std::optional<bool> decode_posterior_mean;
  int window = 0;             // observed frames scored: 0 every one, else the last `window`
  int commands_ahead = 1;     // frames of commands in each reply
  bool include_plan = false;  // each reply carries the whole current plan
  // The time a step may take, from the observation's arrival to the reply; a later reply still
  // comes, and counts as a deadline miss. 0: no step deadline.
  absl::Duration step_deadline = absl::ZeroDuration();
  absl::Duration deadline = absl::ZeroDuration();  // the whole session's; 0: the connection's
};

// The server's answer to the opening (frame 0) or to one observed frame.
struct ControlStep {
  int frame = 0;  // t, the last observed frame
  // Frames t+1..t+commands_ahead (fewer near the end; none after the last frame): the plan's,
  // or with command_smoothing the mean of the last plans'; every dim raw, row-major [n, D]: a
  // robot executes their motor dims.
  Trajectory commands;
  Trajectory plan;  // [T, D]: frames 0..t reconstructed, t+1.. planned; only with include_plan
  int iterations = 0;
  double loss = 0;
  double reconstruction = 0;
  double goal_deviation = 0;  // squared error of the plan's last frame on the goal dims
  double kld_pq_sum = 0;
  double observed_rmse = 0;  // of the reconstruction on the scored observed frames
  double step_time_s = 0;    // on the server, from the observation's arrival to the reply
  bool deadline_missed = false;
};

// One open session. Not thread-safe: one controller drives it. Destroying an unfinished session
// cancels it.
class ControlSession {
 public:
  ~ControlSession();
  ControlSession(const ControlSession&) = delete;
  ControlSession& operator=(const ControlSession&) = delete;

  const std::string& session_id() const;
  // The reply to the opening, then to the last Observe.
  const ControlStep& last_step() const { return last_; }

  // `frame`: frame last_step().frame + 1 as observed, every dim raw. An error (a bad frame, the
  // session's deadline or idle timeout, the server gone or draining) ends the session; so does
  // an Observe after Finish or Cancel (FAILED_PRECONDITION).
  absl::StatusOr<ControlStep> Observe(const std::vector<double>& frame);
  // Ends the session cleanly (the server frees it); OK when it was open.
  absl::Status Finish();
  // Ends the session at once. Idempotent.
  void Cancel();

 private:
  friend class Planner;
  struct Impl;
  explicit ControlSession(std::unique_ptr<Impl> impl);

  std::unique_ptr<Impl> impl_;
  ControlStep last_;
};

}  // namespace glean::client

#endif  // GLEAN_CLIENT_CONTROL_SESSION_H_
