// The soak's printed figures: one line per report interval, the run's summary, and the RSS
// growth rule that decides, with the outcomes, whether the run passed.
#ifndef GLEAN_BENCH_SOAK_SOAK_REPORT_H_
#define GLEAN_BENCH_SOAK_SOAK_REPORT_H_

#include <string>
#include <vector>

#include "bench/soak/proc_status.h"
#include "bench/soak/soak_recorder.h"

namespace glean::soak {

// "OK 120 CANCELLED 24 UNAVAILABLE 1": every code with its count; "none" when empty.
std::string FormatCodes(const std::map<absl::StatusCode, int>& codes);

// One report line: elapsed, calls done in the run so far, the interval's rate, outcomes and
// latency quantiles, and the daemon's RSS and threads.
std::string FormatInterval(double elapsed_s, int done_so_far, double interval_s,
                           const Tally& interval, const ProcStatus& daemon);

// The RSS growth rule: the median RSS of the last third of the reports over the median of the
// second third, minus one (0.1: 10% more). Fewer than three reports: 0 (too short to judge).
double RssGrowth(const std::vector<double>& rss_mb);

// The summary lines of the whole run.
std::string FormatSummary(const std::string& what, double elapsed_s, const Tally& total,
                          const std::vector<double>& rss_mb,
                          const std::vector<ProcStatus>& samples);

}  // namespace glean::soak

#endif  // GLEAN_BENCH_SOAK_SOAK_REPORT_H_
