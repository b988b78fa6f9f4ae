#include "base/work_queue.h"

#include <algorithm>
#include <utility>

#include "absl/strings/str_cat.h"

namespace glean {

WorkQueue::WorkQueue(int workers, int queue_capacity) : queue_capacity_(queue_capacity) {
  for (int i = 0; i < workers; ++i) threads_.emplace_back([this] { WorkerLoop(); });
}

WorkQueue::~WorkQueue() {
  {
    absl::MutexLock lock(&mu_);
    accepting_ = false;
    stopping_ = true;
  }
  for (std::thread& t : threads_) t.join();
}

absl::StatusOr<int> WorkQueue::Submit(Job job) {
  absl::MutexLock lock(&mu_);
  if (!accepting_) return absl::UnavailableError("the server is shutting down");
  // Counted against workers + capacity together, so that jobs a worker has not yet taken off
  // the queue do not count as waiting while that worker is idle.
  const int waiting = static_cast<int>(queue_.size());
  const int workers = static_cast<int>(threads_.size());
  if (running_ + waiting >= workers + queue_capacity_) {
    return absl::ResourceExhaustedError(
        absl::StrCat("the queue is full (", waiting, " waiting, ", running_, " running)"));
  }
  queue_.push_back(std::move(job));
  return std::max(0, running_ + waiting + 1 - workers);
}

void WorkQueue::StopAccepting() {
  absl::MutexLock lock(&mu_);
  accepting_ = false;
}

bool WorkQueue::WaitIdle(absl::Duration timeout) {
  absl::MutexLock lock(&mu_);
  auto idle = [this]()
                  ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return queue_.empty() && running_ == 0; };
  return mu_.AwaitWithTimeout(absl::Condition(&idle), timeout);
}

int WorkQueue::queued() const {
  absl::MutexLock lock(&mu_);
  return static_cast<int>(queue_.size());
}

int WorkQueue::running() const {
  absl::MutexLock lock(&mu_);
  return running_;
}

void WorkQueue::WorkerLoop() {
  for (;;) {
    Job job;
    {
      absl::MutexLock lock(&mu_);
      auto ready = [this]()
                       ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return !queue_.empty() || stopping_; };
      mu_.Await(absl::Condition(&ready));
      if (queue_.empty()) return;
      job = std::move(queue_.front());
      queue_.pop_front();
      ++running_;
    }
    job();
    absl::MutexLock lock(&mu_);
    --running_;
  }
}

}  // namespace glean
