// One RunEpisode stream: a stepped episode driven by its client (simulator.proto). The stream
// runs on one episode thread from start to end (Run), so the episode's ODE world never changes
// threads; the reactor callbacks only record what arrived. One read and one write are in flight
// at most, and each message is answered before the next is read.
//
// It blocks where the other streams use rpc::StreamOutbox (reactor-driven, fed from any thread):
// ODE's world is pinned to the thread that created it, so the one thread that steps the episode
// must also wait for each message and for each answer's write; an outbox would add a second
// driver to a stream this thread already sequences.
#ifndef GLEAN_SIM_SERVICE_EPISODE_STREAM_H_
#define GLEAN_SIM_SERVICE_EPISODE_STREAM_H_

#include <atomic>
#include <memory>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "glean/v1/simulator.grpc.pb.h"
#include "sim/arm_model.h"
#include "sim/episode.h"
#include "sim/service/sim_metrics.h"
#include "sim/stepped_episode.h"

namespace glean::sim {

struct EpisodeStreamConfig {
  const ArmModel* arm = nullptr;
  EpisodeOptions defaults;  // frames, frame and physics times, release and settling
  absl::Duration idle_timeout = absl::Seconds(30);
  bool real_time = false;  // answer frame k no earlier than start + k * frame_duration_s
  SimMetrics* metrics = nullptr;
  // Set once the drain timeout is over: open episodes end with UNAVAILABLE.
  const std::atomic<bool>* end_now = nullptr;
};

// Created by SimulatorService::RunEpisode, deletes itself in OnDone. Its methods other than the
// gRPC callbacks are called by the one thread that runs it. The config's pointers must outlive it.
class EpisodeStream final
    : public grpc::ServerBidiReactor<glean::v1::EpisodeRequest, glean::v1::EpisodeResponse> {
 public:
  explicit EpisodeStream(EpisodeStreamConfig config);

  // Serves the episode until it ends, then finishes the stream. Call once, on an episode thread.
  void Run();
  // Finishes the stream without running it (no episode thread is free, or shutting down).
  void Reject(const absl::Status& status);

  void OnReadDone(bool ok) override;
  void OnWriteDone(bool ok) override;
  void OnCancel() override;
  void OnDone() override { delete this; }

 private:
  enum class ReadResult { kMessage, kHalfClosed, kCancelled, kIdle, kEndNow };

  ReadResult Read();
  bool Write();
  // Waits until `until` or a cancel; false on cancel.
  bool SleepUntil(absl::Time until);
  // The whole episode; OK once the report is written and the client half-closes.
  absl::Status Serve();
  absl::Status Step(SteppedEpisode& episode, const glean::v1::EpisodeStep& step, absl::Time start,
                    int* late_steps);
  absl::Status EndedEarly(ReadResult why, int frame) const;

  const EpisodeStreamConfig config_;
  double frame_duration_s_ = 0;  // this episode's, once started
  bool success_ = false;         // of the report, once written
  glean::v1::EpisodeRequest request_;
  glean::v1::EpisodeResponse response_;
  absl::Mutex mu_;
  bool read_done_ ABSL_GUARDED_BY(mu_) = false;
  bool read_ok_ ABSL_GUARDED_BY(mu_) = false;
  bool write_done_ ABSL_GUARDED_BY(mu_) = false;
  bool write_ok_ ABSL_GUARDED_BY(mu_) = false;
  bool cancelled_ ABSL_GUARDED_BY(mu_) = false;
};

}  // namespace glean::sim

#endif  // GLEAN_SIM_SERVICE_EPISODE_STREAM_H_
