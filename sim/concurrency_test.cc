#include <thread>
#include <vector>

#include "gtest/gtest.h"
#include "sim/demonstrator.h"
#include "sim/episode.h"

namespace glean::sim {
namespace {

// Episodes on several threads at once give the reports they give alone.
TEST(ConcurrencyTest, ParallelEpisodesMatchSequentialOnes) {
  const ArmModel arm;
  constexpr int kThreads = 3;
  std::vector<Scene> scenes;
  std::vector<FrameMatrix> plans;
  std::vector<std::string> expected;
  for (int t = 0; t < kThreads; ++t) {
    scenes.push_back(*SampleScene(arm, 300 + t, TaskByIndex(t)));
    absl::StatusOr<Demonstration> d = Demonstrate(arm, scenes.back(), DemoOptions());
    ASSERT_TRUE(d.ok()) << d.status();
    plans.push_back(d->frames);
    EpisodeOptions o;
    o.record_frames = true;
    expected.push_back(ReportToText(*ExecutePlan(arm, scenes.back(), plans.back(), o)));
  }
  std::vector<std::vector<std::string>> got(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int rep = 0; rep < 4; ++rep) {
        EpisodeOptions o;
        o.record_frames = true;
        absl::StatusOr<EpisodeReport> r = ExecutePlan(arm, scenes[t], plans[t], o);
        got[t].push_back(r.ok() ? ReportToText(*r) : std::string(r.status().message()));
      }
    });
  }
  for (std::thread& th : threads) th.join();
  for (int t = 0; t < kThreads; ++t) {
    for (const std::string& g : got[t]) EXPECT_EQ(g, expected[t]) << "thread " << t;
  }
}

}  // namespace
}  // namespace glean::sim
