// The outgoing side of one server stream of either daemon (a Plan's, a Control session's, a
// GenerateDemonstrations call's): the messages waiting to be written, one write in flight, reads
// started on request, and exactly one Finish once every waiting message is written.
#ifndef GLEAN_RPC_STREAM_OUTBOX_H_
#define GLEAN_RPC_STREAM_OUTBOX_H_

#include <cstddef>
#include <deque>
#include <functional>
#include <optional>
#include <utility>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/synchronization/mutex.h"
#include "grpcpp/support/status.h"
#include "rpc/status.h"

namespace glean::rpc {

// `Reactor` is a gRPC server write or bidi reactor for `Message`. The reactor calls Attach once it
// exists, OnWriteDone from its reaction and Detach from OnDone; anything else may Push, Finish
// and (bidi) StartRead from any thread. Every reactor operation is started outside the mutex
// (gRPC may run a reaction inline), and Finish waits until no other thread is about to start
// one, so nothing touches the reactor after Finish, whose OnDone deletes it. Thread-safe; owned
// by the call object that both the reactor and the work share.
template <typename Reactor, typename Message>
class StreamOutbox {
 public:
  // Once `max_pending` messages wait, a message for which `coalescable` is true replaces the
  // newest waiting one if that one is coalescable too: a slow reader cannot grow the server's
  // memory with progress reports.
  explicit StreamOutbox(std::function<bool(const Message&)> coalescable, size_t max_pending = 8)
      : coalescable_(std::move(coalescable)), max_pending_(max_pending) {}

  void Attach(Reactor* reactor) ABSL_LOCKS_EXCLUDED(mu_) {
    {
      absl::MutexLock lock(&mu_);
      reactor_ = reactor;
    }
    Pump();
  }

  void Detach() ABSL_LOCKS_EXCLUDED(mu_) {
    absl::MutexLock lock(&mu_);
    reactor_ = nullptr;
  }

  // Queues `message`; false (and dropped) once the client is gone or the stream is finishing.
  bool Push(Message message) ABSL_LOCKS_EXCLUDED(mu_) {
    {
      absl::MutexLock lock(&mu_);
      if (client_gone_ || final_status_.has_value()) return false;
      if (pending_.size() >= max_pending_ && coalescable_ && coalescable_(message) &&
          coalescable_(pending_.back())) {
        pending_.back() = std::move(message);
      } else {
        pending_.push_back(std::move(message));
      }
    }
    Pump();
    return true;
  }

  // Ends the stream with `status` after the waiting messages. The first call wins; returns
  // whether this one did.
  bool Finish(const absl::Status& status) ABSL_LOCKS_EXCLUDED(mu_) {
    {
      absl::MutexLock lock(&mu_);
      if (final_status_.has_value()) return false;
      final_status_ = ToGrpcStatus(status);
    }
    Pump();
    return true;
  }

  // Blocks until every message pushed so far is written, or the client is gone; returns whether
  // they were all written. For a producer on a thread of its own that must not run ahead of a
  // slow reader; never call it from a reaction, which the writes it waits for may need.
  bool WaitWritten() ABSL_LOCKS_EXCLUDED(mu_) {
    absl::MutexLock lock(&mu_);
    auto written = [this]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
      return client_gone_ || (pending_.empty() && !write_in_flight_);
    };
    mu_.Await(absl::Condition(&written));
    return !client_gone_;
  }

  // Starts one read into `*into` (bidi streams only) unless the stream is finishing.
  template <typename Request>
  void StartRead(Request* into) ABSL_LOCKS_EXCLUDED(mu_) {
    Reactor* reactor = nullptr;
    {
      absl::MutexLock lock(&mu_);
      if (reactor_ == nullptr || final_status_.has_value() || finish_called_) return;
      reactor = reactor_;
      ++starting_;
    }
    reactor->StartRead(into);
    Started();
  }

  // The reactor's OnWriteDone; returns `ok` (false: the client is gone, and what waits is
  // dropped).
  bool OnWriteDone(bool ok) ABSL_LOCKS_EXCLUDED(mu_) {
    {
      absl::MutexLock lock(&mu_);
      write_in_flight_ = false;
      if (!ok) {
        client_gone_ = true;
        pending_.clear();
      }
    }
    Pump();
    return ok;
  }

 private:
  // Starts the next write, or Finish once nothing is left to write and no other thread is about
  // to start an operation.
  void Pump() ABSL_LOCKS_EXCLUDED(mu_) {
    Reactor* reactor = nullptr;
    std::optional<grpc::Status> finish;
    {
      absl::MutexLock lock(&mu_);
      if (reactor_ == nullptr || write_in_flight_ || finish_called_) return;
      if (!pending_.empty()) {
        writing_ = std::move(pending_.front());
        pending_.pop_front();
        write_in_flight_ = true;
        ++starting_;
      } else if (final_status_.has_value() && starting_ == 0) {
        finish_called_ = true;
        finish = *final_status_;
      } else {
        return;
      }
      reactor = reactor_;
    }
    // The reactor is alive: it is deleted only in OnDone, which follows Finish.
    if (finish.has_value()) {
      reactor->Finish(*finish);
      return;
    }
    reactor->StartWrite(&writing_);
    Started();
  }

  // An operation has been started; a Finish that waited for it may go now.
  void Started() ABSL_LOCKS_EXCLUDED(mu_) {
    {
      absl::MutexLock lock(&mu_);
      --starting_;
    }
    Pump();
  }

  const std::function<bool(const Message&)> coalescable_;
  const size_t max_pending_;
  absl::Mutex mu_;
  Reactor* reactor_ ABSL_GUARDED_BY(mu_) = nullptr;
  std::deque<Message> pending_ ABSL_GUARDED_BY(mu_);
  Message writing_;  // the write in flight; touched only by the thread that starts it
  bool write_in_flight_ ABSL_GUARDED_BY(mu_) = false;
  int starting_ ABSL_GUARDED_BY(mu_) =
      0;  // threads between deciding on an operation and starting it
  bool client_gone_ ABSL_GUARDED_BY(mu_) = false;
  std::optional<grpc::Status> final_status_ ABSL_GUARDED_BY(mu_);
  bool finish_called_ ABSL_GUARDED_BY(mu_) = false;
};

}  // namespace glean::rpc

#endif  // GLEAN_RPC_STREAM_OUTBOX_H_
