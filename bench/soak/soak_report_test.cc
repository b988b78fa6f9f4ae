// The soak's verdict: which outcomes it expects, its quantiles, and the RSS growth rule.
#include "bench/soak/soak_report.h"

#include <unistd.h>

#include "absl/strings/match.h"
#include "bench/soak/proc_status.h"
#include "bench/soak/soak_recorder.h"
#include "gtest/gtest.h"

namespace glean::soak {
namespace {

TEST(SoakVerdict, CancelledIsExpectedOnlyOfTheCallsTheSoakStops) {
  EXPECT_TRUE(Expected(CallKind::kPlain, absl::StatusCode::kOk));
  EXPECT_FALSE(Expected(CallKind::kPlain, absl::StatusCode::kCancelled));
  EXPECT_TRUE(Expected(CallKind::kCancelPlan, absl::StatusCode::kCancelled));
  EXPECT_TRUE(Expected(CallKind::kClientDropped, absl::StatusCode::kCancelled));
  EXPECT_TRUE(Expected(CallKind::kCancelPlan, absl::StatusCode::kOk));
  EXPECT_FALSE(Expected(CallKind::kCancelPlan, absl::StatusCode::kUnavailable));
  EXPECT_FALSE(Expected(CallKind::kClientDropped, absl::StatusCode::kResourceExhausted));
}

TEST(SoakVerdict, RecorderCountsIntervalsAndTheWholeRun) {
  Recorder r;
  r.Record(CallKind::kPlain, absl::StatusCode::kOk, 0.1);
  r.Record(CallKind::kCancelPlan, absl::StatusCode::kCancelled, 0.2);
  r.Record(CallKind::kPlain, absl::StatusCode::kUnavailable, 0.3);
  const Tally first = r.TakeInterval();
  EXPECT_EQ(first.done, 3);
  EXPECT_EQ(first.cancel_plan, 1);
  EXPECT_EQ(first.unexpected_count(), 1);
  EXPECT_EQ(first.unexpected.at(absl::StatusCode::kUnavailable), 1);
  ASSERT_EQ(first.latency_s.size(), 1u);  // only the OK call's
  r.Record(CallKind::kClientDropped, absl::StatusCode::kCancelled, 0.4);
  const Tally second = r.TakeInterval();
  EXPECT_EQ(second.done, 1);
  EXPECT_EQ(second.client_dropped, 1);
  EXPECT_EQ(second.unexpected_count(), 0);
  const Tally total = r.Total();
  EXPECT_EQ(total.done, 4);
  EXPECT_EQ(total.unexpected_count(), 1);
  EXPECT_EQ(FormatCodes(total.by_code), "OK 1 CANCELLED 2 UNAVAILABLE 1");
}

TEST(SoakVerdict, QuantileIsTheNearestRank) {
  EXPECT_EQ(Quantile({}, 0.5), 0);
  EXPECT_EQ(Quantile({3, 1, 2}, 0.5), 2);
  EXPECT_EQ(Quantile({3, 1, 2}, 0), 1);
  EXPECT_EQ(Quantile({3, 1, 2}, 1), 3);
}

TEST(SoakVerdict, RssGrowthComparesTheLastThirdWithTheSecond) {
  // Warm-up in the first third does not count: 10 -> 100 MB, then flat.
  EXPECT_DOUBLE_EQ(RssGrowth({10, 50, 100, 100, 100, 100}), 0);
  // Second third median 100, last third median 130: 30% growth.
  EXPECT_NEAR(RssGrowth({100, 100, 100, 100, 100, 130, 130, 130, 130}), 0.3, 1e-12);
  // A shrinking daemon grows by a negative fraction.
  EXPECT_LT(RssGrowth({100, 100, 100, 90, 80, 80}), 0);
  // Too short to judge.
  EXPECT_EQ(RssGrowth({10, 20}), 0);
}

TEST(SoakVerdict, ReadsThisProcessStatusAndNamesAMissingPid) {
  absl::StatusOr<ProcStatus> self = ReadProcStatus(::getpid());
  ASSERT_TRUE(self.ok()) << self.status();
  EXPECT_GT(self->rss_mb, 0);
  EXPECT_GE(self->threads, 1);
  absl::StatusOr<ProcStatus> gone = ReadProcStatus(-5);
  EXPECT_EQ(gone.status().code(), absl::StatusCode::kNotFound);
  EXPECT_TRUE(absl::StrContains(gone.status().message(), "-5"));
  EXPECT_EQ(FindChild("/no/such/binary-xyz").status().code(), absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace glean::soak
