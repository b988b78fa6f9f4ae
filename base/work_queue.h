// A fixed set of worker threads with a bounded queue in front of them: the planner threads of
// glean-server and the episode threads of glean-sim.
#ifndef GLEAN_BASE_WORK_QUEUE_H_
#define GLEAN_BASE_WORK_QUEUE_H_

#include <deque>
#include <functional>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"

namespace glean {

// A fixed set of worker threads that run submitted jobs in FIFO order, with at most
// `queue_capacity` jobs waiting. A job that should no longer run (its client left) still runs,
// and is expected to notice and return at once. Thread-safe; owned by a daemon's main;
// destruction stops accepting, runs what is queued and joins the workers.
class WorkQueue {
 public:
  using Job = std::function<void()>;

  WorkQueue(int workers, int queue_capacity);
  ~WorkQueue();
  WorkQueue(const WorkQueue&) = delete;
  WorkQueue& operator=(const WorkQueue&) = delete;

  // Queues `job`; returns how many jobs will start before it (0: a worker takes it at once).
  // RESOURCE_EXHAUSTED when workers + queue_capacity jobs are already queued or running;
  // UNAVAILABLE once StopAccepting was called.
  absl::StatusOr<int> Submit(Job job) ABSL_LOCKS_EXCLUDED(mu_);

  // Refuses new jobs from now on; queued and running ones continue.
  void StopAccepting() ABSL_LOCKS_EXCLUDED(mu_);
  // Waits until no job is queued or running; false on timeout.
  bool WaitIdle(absl::Duration timeout) ABSL_LOCKS_EXCLUDED(mu_);

  int workers() const { return static_cast<int>(threads_.size()); }
  int queue_capacity() const { return queue_capacity_; }
  int queued() const ABSL_LOCKS_EXCLUDED(mu_);
  int running() const ABSL_LOCKS_EXCLUDED(mu_);

 private:
  void WorkerLoop() ABSL_LOCKS_EXCLUDED(mu_);

  const int queue_capacity_;
  mutable absl::Mutex mu_;
  std::deque<Job> queue_ ABSL_GUARDED_BY(mu_);
  int running_ ABSL_GUARDED_BY(mu_) = 0;
  bool accepting_ ABSL_GUARDED_BY(mu_) = true;
  bool stopping_ ABSL_GUARDED_BY(mu_) = false;
  std::vector<std::thread> threads_;
};

}  // namespace glean

#endif  // GLEAN_BASE_WORK_QUEUE_H_
