// A progress line for long work: rate and ETA, rewritten in place on a terminal and printed as
// plain lines otherwise (logs, CI).
#ifndef GLEAN_BASE_PROGRESS_LINE_H_
#define GLEAN_BASE_PROGRESS_LINE_H_

#include <cstdint>
#include <cstdio>
#include <string>

#include "absl/time/clock.h"
#include "absl/time/time.h"

namespace glean {

// Not thread-safe; one owner prints.
class ProgressLine {
 public:
  // `total` units of work starting at `done`; `unit` names them ("epochs").
  ProgressLine(int64_t done, int64_t total, std::string unit, std::FILE* out = stderr);

  // Reports that `done` units are finished, with a free-form detail text.
  void Update(int64_t done, const std::string& detail);
  // Ends the line (a newline on a terminal).
  void Finish();

  double rate() const { return rate_; }

 private:
  int64_t start_done_, total_;
  std::string unit_;
  std::FILE* out_;
  bool tty_;
  absl::Time start_;
  double rate_ = 0;
};

}  // namespace glean

#endif  // GLEAN_BASE_PROGRESS_LINE_H_
