#include "sim/service/sim_metrics.h"

#include "rpc/metrics.h"

namespace glean::sim {

SimMetrics::SimMetrics(const std::string& version)
    : registry_(std::make_shared<prometheus::Registry>()),
      episodes_(rpc::AddCounterFamily(*registry_, "glean_sim_episodes_total",
                                      "ExecutePlan requests by outcome")),
      duration_(rpc::AddHistogram(*registry_, "glean_sim_episode_duration_seconds",
                                  "Wall time of executed episodes",
                                  {0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10})),
      simulated_(rpc::AddCounter(*registry_, "glean_sim_simulated_seconds_total",
                                 "Simulated time of executed episodes")),
      demonstrations_(rpc::AddCounter(*registry_, "glean_sim_demonstrations_total",
                                      "Demonstrations generated for GenerateDemonstrations")),
      queue_length_(rpc::AddGauge(*registry_, "glean_sim_queue_length",
                                  "Requests waiting for an episode thread")),
      open_episodes_(rpc::AddGauge(*registry_, "glean_sim_episodes",
                                   "Stepped episodes (RunEpisode streams) open now")),
      stepped_episodes_(rpc::AddCounterFamily(*registry_, "glean_sim_stepped_episodes_total",
                                              "Stepped episodes by outcome")),
      step_duration_(rpc::AddHistogram(
          *registry_, "glean_sim_step_duration_seconds",
          "Wall time of one stepped-episode step, from its command to its frame, without pacing",
          {0.0005, 0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.25})),
      late_steps_(rpc::AddCounter(*registry_, "glean_sim_late_steps_total",
                                  "Steps of paced (--real_time) episodes whose command came after "
                                  "its frame's time")) {
  rpc::AddBuildInfo(*registry_, "glean_sim_build_info",
                    "Always 1; the labels say which glean-sim runs", version);
}

void SimMetrics::EpisodeEnded(const std::string& outcome) {
  episodes_.Add({{"outcome", outcome}}).Increment();
}

void SimMetrics::EpisodeRan(double wall_s, double simulated_s) {
  duration_.Observe(wall_s);
  simulated_.Increment(simulated_s);
}

void SimMetrics::DemonstrationsGenerated(int count) { demonstrations_.Increment(count); }
void SimMetrics::SetQueueLength(int jobs) { queue_length_.Set(jobs); }
void SimMetrics::SteppedEpisodeOpened() { open_episodes_.Increment(); }
void SimMetrics::SteppedEpisodeEnded(const std::string& outcome) {
  open_episodes_.Decrement();
  stepped_episodes_.Add({{"outcome", outcome}}).Increment();
}
void SimMetrics::StepTook(double wall_s) { step_duration_.Observe(wall_s); }
void SimMetrics::StepLate() { late_steps_.Increment(); }

}  // namespace glean::sim
