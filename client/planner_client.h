// The C++ client of glean-server: model listing and streamed GLean plans, with deadlines and
// retries. No gRPC or protobuf types appear here.
#ifndef GLEAN_CLIENT_PLANNER_CLIENT_H_
#define GLEAN_CLIENT_PLANNER_CLIENT_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"

namespace glean::client {

// TLS for a connection. With ca_file empty the connection is plaintext.
struct TlsOptions {
  std::string ca_file;    // PEM roots the server's certificate must chain to; set: TLS
  std::string cert_file;  // PEM client certificate chain, for mutual TLS (with key_file)
  std::string key_file;   // PEM private key of cert_file
  // The name the server's certificate must carry (empty: the host of the target).
  std::string server_name;
};

struct ConnectionOptions {
  absl::Duration deadline = absl::Minutes(10);  // per call, unless the call sets its own
  // Unary calls refused UNAVAILABLE (no server yet, or one shutting down) are retried by gRPC's
  // retry policy: jittered exponential backoff, every attempt within the call's one deadline.
  int max_attempts = 5;
  absl::Duration initial_backoff = absl::Milliseconds(100);
  absl::Duration max_backoff = absl::Seconds(5);
  // A plan stream or a control start refused UNAVAILABLE before the server accepted it is
  // started again (same seed, same plan) only when the caller sets this.
  bool retry_plan_streams = false;
  TlsOptions tls;
  std::string token;  // bearer token sent with every call (empty: none)
};

// A token file's token: its first line that is neither empty nor a '#' comment, trimmed.
// NOT_FOUND naming the path when unreadable; INVALID_ARGUMENT when it holds no token.
absl::StatusOr<std::string> ReadTokenFile(const std::string& path);

// A T x D trajectory in raw units, row-major.
struct Trajectory {
  int steps = 0;
  std::vector<std::string> names;
  std::vector<std::string> units;
  std::vector<double> values;

  int dims() const { return static_cast<int>(names.size()); }
  double at(int step, int dim) const { return values[static_cast<size_t>(step) * dims() + dim]; }
};

struct DimensionInfo {
  std::string name;
  std::string unit;
  double min = 0;  // the codec range: requests must stay inside it
  double max = 0;
};

struct ModelInfo {
  std::string name;
  int64_t version = 0;
  std::vector<int64_t> versions;
  std::string kind;  // "glean", "fm", "si"
  int timesteps = 0;
  std::vector<int> layer_neurons;
  std::vector<double> meta_prior;  // w per layer (glean; 0 for fm and si)
  // The weight of the first frame's error in training (1: as the paper trains).
  double initial_frame_weight = 1;
  std::vector<DimensionInfo> dims;
  std::vector<int> goal_dims;  // the dims a goal gives, in request order
  int default_iterations = 0;
  double default_rate = 0;
  int default_candidates = 0;
  int default_step_iterations = 0;  // of a control session's steps after the first
  // A warm-started plan's (0: the cold ones); default_warm_iterations set, the model's control
  // sessions start warm unless they say otherwise.
  int default_warm_candidates = 0;
  int default_warm_iterations = 0;
  int64_t trained_epochs = 0;
  uint64_t trained_seed = 0;
  std::string dataset_digest;
};

// A plan's options, as glean.v1.PlanOptions carries them; those left at 0 take the model's
// defaults. A plan request's, and a control session's first plan's.
struct PlanOptions {
  int iterations = 0;
  double rate = 0;
  int candidates = 0;
  uint64_t seed = 0;
  int progress_interval = 0;  // iterations between progress reports (0: 10)
  bool include_best_plan = false;
  bool return_all_candidates = false;
  // Frames 1..hold_frames also score hold_dims at their initial values (0: the paper's plan).
  int hold_frames = 0;
  std::vector<int> hold_dims;
  // Candidates start from the model's nearest trained sequences (GLean, SI). Unset: cold for a
  // plan; a control session starts warm when its model carries warm defaults.
  std::optional<bool> warm_start;
  // Stop once the lowest loss improved by less than stop_tolerance (0: 0.001) x its magnitude
  // over the last stop_window iterations (0: run every iteration).
  int stop_window = 0;
  double stop_tolerance = 0;
};

// `options` as the glean.v1.PlanOptions message Plan and StartControl send, serialized: for a
// caller that plans without the network (`glean plan`'s local backend) to read them as the server
// does, through the one conversion each way.
std::string SerializePlanOptions(const PlanOptions& options);

struct PlanRequest {
  std::string model;
  int64_t version = 0;          // 0: the highest
  std::vector<double> initial;  // every dim, raw
  std::vector<double> goal;     // the model's goal dims, raw
  PlanOptions options;
  absl::Duration deadline = absl::ZeroDuration();  // 0: the connection's deadline
};

struct PlanAccepted {
  std::string plan_id;
  int queue_position = 0;
  std::string model;
  int64_t version = 0;
};

struct PlanProgress {
  int iteration = 0;
  double best_loss = 0;
  double mean_loss = 0;
  double goal_deviation = 0;
  double kld = 0;
  Trajectory best_plan;  // only with include_best_plan
};

struct PlanResult {
  std::string plan_id;
  Trajectory plan;
  double loss = 0;
  double reconstruction = 0;
  std::vector<double> complexity;
  double kld_pq_sum = 0;
  double kld_pq_mean = 0;
  double goal_deviation = 0;
  int iterations = 0;      // the iterations run
  bool converged = false;  // the stop rule (stop_window) ended them before `iterations`
  double wall_time_s = 0;
  double queue_time_s = 0;
  std::string model;
  int64_t version = 0;
  uint64_t seed = 0;
  int best_candidate = 0;
  std::vector<double> candidate_loss;
  std::vector<Trajectory> candidates;  // only with return_all_candidates
};

class ControlSession;  // control_session.h
struct ControlSettings;

// Return false to stop the plan; Plan then returns CANCELLED.
using ProgressCallback = std::function<bool(const PlanProgress&)>;
using AcceptedCallback = std::function<void(const PlanAccepted&)>;

// A connection to one glean-server (or, with "ipv4:a:1,b:2" style targets, several, spread by
// round robin). Thread-safe: calls may run concurrently from many threads.
class Planner {
 public:
  static absl::StatusOr<std::unique_ptr<Planner>> Connect(const std::string& target,
                                                          const ConnectionOptions& options = {});
  ~Planner();
  Planner(const Planner&) = delete;
  Planner& operator=(const Planner&) = delete;

  absl::StatusOr<std::vector<ModelInfo>> ListModels();
  absl::StatusOr<ModelInfo> GetModel(const std::string& name, int64_t version = 0);
  // Streams one plan. With retry_plan_streams, a retry after UNAVAILABLE starts the plan afresh
  // (same seed, same plan), so `accepted` and `progress` may be called again from the start.
  absl::StatusOr<PlanResult> Plan(const PlanRequest& request,
                                  const ProgressCallback& progress = nullptr,
                                  const AcceptedCallback& accepted = nullptr);
  absl::Status CancelPlan(const std::string& plan_id);
  // Opens an online-planning session (control_session.h): sends the start and waits for the
  // first plan's step. A start refused UNAVAILABLE is retried as Plan is.
  absl::StatusOr<std::unique_ptr<ControlSession>> StartControl(const ControlSettings& settings);

 private:
  struct Impl;
  explicit Planner(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace glean::client

#endif  // GLEAN_CLIENT_PLANNER_CLIENT_H_
