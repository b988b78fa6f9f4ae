// glean.v1.Simulator: the description, plan execution, streamed demonstrations and stepped
// episodes. Reactors only validate and schedule; episodes run on WorkQueues whose threads the
// simulator owns (stepped episodes on a queue of their own, one thread each for the whole
// stream).
#ifndef GLEAN_SIM_SERVICE_SIMULATOR_SERVICE_H_
#define GLEAN_SIM_SERVICE_SIMULATOR_SERVICE_H_

#include <atomic>
#include <cstdint>

#include "absl/time/time.h"
#include "base/work_queue.h"
#include "glean/v1/simulator.grpc.pb.h"
#include "rpc/auth.h"
#include "sim/arm_model.h"
#include "sim/demonstrator.h"
#include "sim/episode.h"
#include "sim/service/sim_metrics.h"

namespace glean::sim {

struct SimServiceOptions {
  DemoOptions demo;               // demo.episode also sets how plans are executed
  int max_demonstrations = 5000;  // per GenerateDemonstrations request
  absl::Duration episode_idle_timeout = absl::Seconds(30);  // RunEpisode: between two messages
  bool real_time = false;  // RunEpisode: answer frame k no earlier than its time
};

// Every call needs a caller with Scope::kUser (rpc/auth.h). Thread-safe. Owned by glean-sim's
// main; the queues, the metrics and auth must outlive it.
class SimulatorService final : public glean::v1::Simulator::CallbackService {
 public:
  // `episodes` runs one RunEpisode stream per thread; no stream waits for one.
  SimulatorService(WorkQueue* queue, WorkQueue* episodes, SimMetrics* metrics,
                   SimServiceOptions options, const rpc::TokenAuth* auth);

  grpc::ServerUnaryReactor* Describe(grpc::CallbackServerContext* context,
                                     const glean::v1::DescribeRequest* request,
                                     glean::v1::SimulatorDescription* response) override;
  grpc::ServerUnaryReactor* ExecutePlan(grpc::CallbackServerContext* context,
                                        const glean::v1::ExecutePlanRequest* request,
                                        glean::v1::EpisodeReport* response) override;
  grpc::ServerWriteReactor<glean::v1::DemonstrationEvent>* GenerateDemonstrations(
      grpc::CallbackServerContext* context,
      const glean::v1::GenerateDemonstrationsRequest* request) override;
  grpc::ServerBidiReactor<glean::v1::EpisodeRequest, glean::v1::EpisodeResponse>* RunEpisode(
      grpc::CallbackServerContext* context) override;

  // From now on requests get UNAVAILABLE, and demonstration streams stop after the current one.
  void BeginShutdown() { shutting_down_.store(true); }
  // Open RunEpisode streams, and ExecutePlan episodes queued or running, end with UNAVAILABLE
  // (the drain timeout is over).
  void EndEpisodes() { end_episodes_.store(true); }

 private:
  const ArmModel arm_;
  WorkQueue* const queue_;
  WorkQueue* const episodes_;
  SimMetrics* const metrics_;
  const SimServiceOptions options_;
  const rpc::TokenAuth* const auth_;
  std::atomic<bool> shutting_down_{false};
  std::atomic<bool> end_episodes_{false};
};

}  // namespace glean::sim

#endif  // GLEAN_SIM_SERVICE_SIMULATOR_SERVICE_H_
