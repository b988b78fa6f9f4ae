// The planner side of the soak: one stream thread sends streamed plans to glean-server back to
// back, a seed per plan, and stops some of them itself (CancelPlan mid-stream, or a client drop)
// so those paths soak too.
#ifndef GLEAN_BENCH_SOAK_PLANNER_STREAMS_H_
#define GLEAN_BENCH_SOAK_PLANNER_STREAMS_H_

#include <atomic>
#include <string>

#include "absl/status/statusor.h"
#include "bench/soak/soak_recorder.h"
#include "client/planner_client.h"

namespace glean::soak {

// What every plan of the soak asks for; the seed and the kind of stop vary per plan.
struct PlannerWorkload {
  client::PlanRequest request;  // model, initial, goal, iterations, candidates, progress
};

// A request for `model` on `planner`: an initial state in the middle of each dim's range and a
// goal away from it, `iterations` x `candidates`, progress five times per plan. NOT_FOUND (and
// others) from GetModel.
absl::StatusOr<PlannerWorkload> MakePlannerWorkload(client::Planner* planner,
                                                    const std::string& model, int iterations,
                                                    int candidates);

// The kind of the `i`-th call of a stream: of every ten, one is cancelled by CancelPlan and one
// dropped by the client, both at the first progress event.
CallKind KindOfCall(int i);

// Sends plans until `stop`, recording each; `stream` makes the seeds of this stream its own.
// Runs on its own thread; `planner` and `recorder` are shared and thread-safe.
void RunPlannerStream(client::Planner* planner, const PlannerWorkload& workload, int stream,
                      const std::atomic<bool>& stop, Recorder* recorder);

}  // namespace glean::soak

#endif  // GLEAN_BENCH_SOAK_PLANNER_STREAMS_H_
