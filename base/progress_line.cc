#include "base/progress_line.h"

#include <unistd.h>

#include "absl/strings/str_format.h"

namespace glean {

ProgressLine::ProgressLine(int64_t done, int64_t total, std::string unit, std::FILE* out)
    : start_done_(done),
      total_(total),
      unit_(std::move(unit)),
      out_(out),
      tty_(::isatty(::fileno(out)) != 0),
      start_(absl::Now()) {}

void ProgressLine::Update(int64_t done, const std::string& detail) {
  const double elapsed = absl::ToDoubleSeconds(absl::Now() - start_);
  rate_ = elapsed > 0 ? (done - start_done_) / elapsed : 0;
  const double eta = rate_ > 0 ? (total_ - done) / rate_ : 0;
  // Slow work (seconds per unit) keeps two decimals, so its rate does not read 0.
  const std::string rate =
      rate_ >= 10 ? absl::StrFormat("%.0f", rate_) : absl::StrFormat("%.2f", rate_);
  const std::string line = absl::StrFormat("%s %d/%d  %s %s/s  %s  ETA %.0fs", unit_, done, total_,
                                           rate, unit_, detail, eta);
  if (tty_) {
    absl::FPrintF(out_, "\r\033[K%s", line);
  } else {
    absl::FPrintF(out_, "%s\n", line);
  }
  std::fflush(out_);
}

void ProgressLine::Finish() {
  if (tty_) absl::FPrintF(out_, "\n");
  std::fflush(out_);
}

}  // namespace glean
