#include "bench/soak/soak_report.h"

#include <algorithm>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace glean::soak {
namespace {

std::string Latencies(const std::vector<double>& latency_s) {
  return absl::StrFormat("p50 %.0f ms p90 %.0f ms p99 %.0f ms", Quantile(latency_s, 0.5) * 1e3,
                         Quantile(latency_s, 0.9) * 1e3, Quantile(latency_s, 0.99) * 1e3);
}

double Median(std::vector<double> v) { return Quantile(std::move(v), 0.5); }

}  // namespace

std::string FormatCodes(const std::map<absl::StatusCode, int>& codes) {
  if (codes.empty()) return "none";
  std::string out;
  for (const auto& [code, count] : codes) {
    absl::StrAppend(&out, out.empty() ? "" : " ", absl::StatusCodeToString(code), " ", count);
  }
  return out;
}

std::string FormatInterval(double elapsed_s, int done_so_far, double interval_s,
                           const Tally& interval, const ProcStatus& daemon) {
  return absl::StrFormat(
      "t %6.0f s  done %7d  rate %6.2f/s  outcomes [%s]  unexpected %d  latency %s  "
      "rss %.1f MB  threads %d",
      elapsed_s, done_so_far, interval_s > 0 ? interval.done / interval_s : 0.0,
      FormatCodes(interval.by_code), interval.unexpected_count(), Latencies(interval.latency_s),
      daemon.rss_mb, daemon.threads);
}

double RssGrowth(const std::vector<double>& rss_mb) {
  const size_t n = rss_mb.size();
  if (n < 3) return 0;
  const std::vector<double> second(rss_mb.begin() + n / 3, rss_mb.begin() + 2 * n / 3);
  const std::vector<double> last(rss_mb.begin() + 2 * n / 3, rss_mb.end());
  const double base = Median(second);
  return base > 0 ? Median(last) / base - 1 : 0;
}

std::string FormatSummary(const std::string& what, double elapsed_s, const Tally& total,
                          const std::vector<double>& rss_mb,
                          const std::vector<ProcStatus>& samples) {
  std::string out = absl::StrFormat(
      "summary %s: %.0f s, %d done, %.2f/s\n"
      "  outcomes [%s]; unexpected [%s]; stopped by CancelPlan %d, dropped by the client %d\n"
      "  latency of the OK calls: %s, max %.0f ms\n",
      what, elapsed_s, total.done, elapsed_s > 0 ? total.done / elapsed_s : 0.0,
      FormatCodes(total.by_code), FormatCodes(total.unexpected), total.cancel_plan,
      total.client_dropped, Latencies(total.latency_s), Quantile(total.latency_s, 1.0) * 1e3);
  if (!rss_mb.empty()) {
    int max_threads = 0;
    for (const ProcStatus& s : samples) max_threads = std::max(max_threads, s.threads);
    absl::StrAppendFormat(
        &out,
        "  daemon rss over %zu reports: first %.1f MB, min %.1f MB, max %.1f MB, last %.1f MB; "
        "growth (median of the last third over the second third) %+.1f%%; threads max %d\n",
        rss_mb.size(), rss_mb.front(), *std::min_element(rss_mb.begin(), rss_mb.end()),
        *std::max_element(rss_mb.begin(), rss_mb.end()), rss_mb.back(), RssGrowth(rss_mb) * 100,
        max_threads);
  }
  return out;
}

}  // namespace glean::soak
