#include "bench/soak/soak_recorder.h"

#include <algorithm>

namespace glean::soak {

int Tally::unexpected_count() const {
  int n = 0;
  for (const auto& [code, count] : unexpected) n += count;
  return n;
}

void Tally::Add(const Tally& other) {
  done += other.done;
  for (const auto& [code, count] : other.by_code) by_code[code] += count;
  for (const auto& [code, count] : other.unexpected) unexpected[code] += count;
  cancel_plan += other.cancel_plan;
  client_dropped += other.client_dropped;
  latency_s.insert(latency_s.end(), other.latency_s.begin(), other.latency_s.end());
}

bool Expected(CallKind kind, absl::StatusCode code) {
  if (code == absl::StatusCode::kOk) return true;
  return kind != CallKind::kPlain && code == absl::StatusCode::kCancelled;
}

void Recorder::Record(CallKind kind, absl::StatusCode code, double latency_s) {
  absl::MutexLock lock(&mu_);
  ++interval_.done;
  ++interval_.by_code[code];
  if (!Expected(kind, code)) ++interval_.unexpected[code];
  if (code == absl::StatusCode::kCancelled && kind == CallKind::kCancelPlan) {
    ++interval_.cancel_plan;
  }
  if (code == absl::StatusCode::kCancelled && kind == CallKind::kClientDropped) {
    ++interval_.client_dropped;
  }
  if (code == absl::StatusCode::kOk) interval_.latency_s.push_back(latency_s);
}

Tally Recorder::TakeInterval() {
  absl::MutexLock lock(&mu_);
  Tally out;
  std::swap(out, interval_);
  total_.Add(out);
  return out;
}

Tally Recorder::Total() {
  absl::MutexLock lock(&mu_);
  Tally out = total_;
  out.Add(interval_);
  return out;
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double rank = q * static_cast<double>(v.size() - 1);
  return v[static_cast<size_t>(rank + 0.5)];
}

}  // namespace glean::soak
