// The outcomes of a soak run's calls: per report interval and for the whole run, counted by
// status code, with the end-to-end latency of each call.
#ifndef GLEAN_BENCH_SOAK_SOAK_RECORDER_H_
#define GLEAN_BENCH_SOAK_SOAK_RECORDER_H_

#include <map>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/synchronization/mutex.h"

namespace glean::soak {

// How a call was meant to end: CANCELLED is expected only of the calls the soak stops itself.
enum class CallKind {
  kPlain,          // runs to the end; only OK is expected
  kCancelPlan,     // stopped mid-stream by CancelPlan; OK or CANCELLED
  kClientDropped,  // dropped by the client mid-stream; OK or CANCELLED
};

// The figures of an interval (or of the whole run).
struct Tally {
  int done = 0;                                // calls that ended, whatever their outcome
  std::map<absl::StatusCode, int> by_code;     // every outcome, OK included
  std::map<absl::StatusCode, int> unexpected;  // outcomes the soak did not ask for
  int cancel_plan = 0;                         // calls stopped by CancelPlan (ended CANCELLED)
  int client_dropped = 0;                      // calls dropped by the client (ended CANCELLED)
  std::vector<double> latency_s;               // of the calls that ended OK

  int unexpected_count() const;
  void Add(const Tally& other);
};

// True when a call of `kind` may end with `code`.
bool Expected(CallKind kind, absl::StatusCode code);

// Owned by the soak's main; shared by its stream threads. Thread-safe.
class Recorder {
 public:
  void Record(CallKind kind, absl::StatusCode code, double latency_s);
  // The interval since the last call, which starts a new one; the run's total keeps it.
  Tally TakeInterval();
  Tally Total();

 private:
  absl::Mutex mu_;
  Tally interval_ ABSL_GUARDED_BY(mu_);
  Tally total_ ABSL_GUARDED_BY(mu_);
};

// The q-quantile (0..1) of `v` by nearest rank; 0 for an empty `v`.
double Quantile(std::vector<double> v, double q);

}  // namespace glean::soak

#endif  // GLEAN_BENCH_SOAK_SOAK_RECORDER_H_
