// glean-sim serve as an operator runs it: the real daemon on 127.0.0.1, driven through the
// client library and the generated stubs.
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_split.h"
#include "base/atomic_file.h"
#include "client/simulator_client.h"
#include "glean/v1/simulator.grpc.pb.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "grpcpp/channel.h"
#include "grpcpp/client_context.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "gtest/gtest.h"
#include "models/csv.h"
#include "tests/testing/daemon_process.h"
#include "tests/testing/metric_value.h"
#include "tests/testing/sanitized.h"
#include "tests/testing/temp_dir.h"

namespace glean {
namespace {

using ::glean::testing::DaemonProcess;
using ::glean::testing::MakeTempDir;
using std::chrono::milliseconds;

const std::string kSim = GLEAN_BIN_DIR "/glean-sim";
const std::string kData = GLEAN_SOURCE_DIR "/data/arm";

// The shipped test demonstrations and their scenes.
struct TestSet {
  std::vector<models::Trajectory> sequences;
  std::vector<client::SimScene> scenes;
};

TestSet LoadTestSet() {
  TestSet t;
  absl::StatusOr<std::string> csv = ReadFile(kData + "/test.csv");
  EXPECT_TRUE(csv.ok());
  absl::StatusOr<models::CsvTable> table = models::ParseCsv(*csv);
  EXPECT_TRUE(table.ok());
  t.sequences = *models::SequencesFromCsv(*table);
  absl::StatusOr<std::string> scenes = ReadFile(kData + "/test_scenes.csv");
  EXPECT_TRUE(scenes.ok());
  std::vector<std::string> lines = absl::StrSplit(*scenes, '\n', absl::SkipWhitespace());
  for (size_t i = 1; i < lines.size(); ++i) {
    std::vector<std::string> f = absl::StrSplit(lines[i], ',');
    client::SimScene s;
    s.task_block = std::stoi(f[1]);
    s.task_disc = std::stoi(f[2]);
    s.blocks_cm = {{std::stod(f[3]), std::stod(f[4])}, {std::stod(f[5]), std::stod(f[6])}};
    s.discs_cm = {{std::stod(f[7]), std::stod(f[8])}, {std::stod(f[9]), std::stod(f[10])}};
    t.scenes.push_back(s);
  }
  return t;
}

client::Trajectory AsPlan(const models::Trajectory& m) {
  client::Trajectory t;
  t.steps = static_cast<int>(m.rows());
  for (int d = 0; d < m.cols(); ++d)
    t.names.push_back("d" + std::to_string(d)), t.units.push_back("");
  for (int k = 0; k < m.rows(); ++k) {
    for (int d = 0; d < m.cols(); ++d) t.values.push_back(m(k, d));
  }
  return t;
}

class SimServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir("sim_service_test_");
    daemon_ = std::make_unique<DaemonProcess>(kSim, std::vector<std::string>{"serve"}, dir_);
    ASSERT_TRUE(daemon_->ok()) << daemon_->log();
    absl::StatusOr<std::unique_ptr<client::Simulator>> sim =
        client::Simulator::Connect(daemon_->address());
    ASSERT_TRUE(sim.ok());
    sim_ = *std::move(sim);
    tests_ = LoadTestSet();
    ASSERT_EQ(tests_.sequences.size(), 20u);
  }

  std::string dir_;
  std::unique_ptr<DaemonProcess> daemon_;
  std::unique_ptr<client::Simulator> sim_;
  TestSet tests_;
};

TEST_F(SimServiceTest, DescribesTheArm) {
  absl::StatusOr<client::SimulatorInfo> info = sim_->Describe();
  ASSERT_TRUE(info.ok()) << info.status();
  EXPECT_EQ(info->frames, 80);
  EXPECT_EQ(info->dim_names.size(), 17u);
  EXPECT_EQ(info->dim_names[11], "block1_x");
  EXPECT_EQ(info->command_dims, (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(info->goal_dims.size(), 9u);
  ASSERT_EQ(info->joints.size(), 7u);
  for (const client::JointInfo& j : info->joints) EXPECT_LT(j.min_deg, j.max_deg);
  EXPECT_EQ(info->block_size_cm, 5);
  EXPECT_EQ(info->home_frame.size(), 17u);
}

TEST_F(SimServiceTest, ADemonstrationExecutedAsAPlanSucceedsAndRepeatsBitForBit) {
  const client::Trajectory plan = AsPlan(tests_.sequences[0]);
  absl::StatusOr<client::EpisodeReport> a = sim_->ExecutePlan(tests_.scenes[0], plan, true);
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_TRUE(a->success);
  EXPECT_LT(a->placement_error_cm, 2.5);
  ASSERT_FALSE(a->grasps.empty());
  EXPECT_EQ(a->grasps[0].block, tests_.scenes[0].task_block);
  EXPECT_EQ(a->frames.steps, 80);
  absl::StatusOr<client::EpisodeReport> b = sim_->ExecutePlan(tests_.scenes[0], plan, true);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(a->placement_error_cm, b->placement_error_cm);
  EXPECT_EQ(a->frames.values, b->frames.values);
}

TEST_F(SimServiceTest, EpisodesInParallelEqualEpisodesOneByOne) {
  std::vector<double> alone;
  for (int i = 0; i < 4; ++i) {
    absl::StatusOr<client::EpisodeReport> r =
        sim_->ExecutePlan(tests_.scenes[i], AsPlan(tests_.sequences[i]));
    ASSERT_TRUE(r.ok());
    alone.push_back(r->placement_error_cm);
  }
  std::vector<double> together(4);
  std::vector<std::thread> threads;
  for (int i = 0; i < 4; ++i) {
    threads.emplace_back([&, i] {
      absl::StatusOr<client::EpisodeReport> r =
          sim_->ExecutePlan(tests_.scenes[i], AsPlan(tests_.sequences[i]));
      together[i] = r.ok() ? r->placement_error_cm : -1;
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(alone, together);
}

TEST_F(SimServiceTest, BadRequestsAreRefusedNamingTheField) {
  const client::Trajectory good = AsPlan(tests_.sequences[0]);
  const client::SimScene scene = tests_.scenes[0];
  auto error = [&](const client::SimScene& s, const client::Trajectory& p) {
    absl::StatusOr<client::EpisodeReport> r = sim_->ExecutePlan(s, p);
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument) << r.status();
    return std::string(r.status().message());
  };
  client::Trajectory p = good;
  p.steps = 79;
  p.values.resize(79 * 17);
  EXPECT_TRUE(absl::StrContains(error(scene, p), "plan.steps = 79; need 80"));
  p = good;
  p.values.pop_back();
  EXPECT_TRUE(absl::StrContains(error(scene, p), "plan.values: 1359 values; need 80 x 17 = 1360"));
  p = good;
  p.values[12 * 17 + 3] = std::nan("");
  EXPECT_TRUE(absl::StrContains(error(scene, p), "plan[12][3]")) << error(scene, p);
  p = good;
  p.values[5 * 17 + 1] = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(absl::StrContains(error(scene, p), "plan[5][1]"));
  p = good;
  p.values[40 * 17 + 2] = 400;
  EXPECT_TRUE(absl::StrContains(error(scene, p), "plan[40][2] (joint_2) = 400 deg is outside"))
      << error(scene, p);
  client::SimScene s = scene;
  s.blocks_cm.pop_back();
  EXPECT_TRUE(absl::StrContains(error(s, good), "scene.blocks: 1 given, need 2"));
  s = scene;
  s.blocks_cm[1] = s.blocks_cm[0];
  EXPECT_TRUE(absl::StrContains(error(s, good), "overlap")) << error(s, good);
  s = scene;
  s.discs_cm[0].first = std::nan("");
  EXPECT_TRUE(absl::StrContains(error(s, good), "scene.disc")) << error(s, good);
}

TEST_F(SimServiceTest, StreamedDemonstrationsMatchTheShippedDataset) {
  // data/arm was made with glean-sim generate --seed 2020; its training split is split 0.
  absl::StatusOr<std::string> csv = ReadFile(kData + "/train.csv");
  ASSERT_TRUE(csv.ok());
  const std::vector<models::Trajectory> train = *models::SequencesFromCsv(*models::ParseCsv(*csv));
  std::vector<client::SimDemonstration> demos;
  absl::Status status =
      sim_->GenerateDemonstrations(2, 2020, [&](const client::SimDemonstration& d) {
        demos.push_back(d);
        return true;
      });
  ASSERT_TRUE(status.ok()) << status;
  ASSERT_EQ(demos.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(demos[i].index, i);
    EXPECT_TRUE(demos[i].report.success);
    ASSERT_EQ(demos[i].trajectory.steps, 80);
    double max_diff = 0;
    for (int k = 0; k < 80; ++k) {
      for (int d = 0; d < 17; ++d) {
        max_diff = std::max(max_diff, std::abs(demos[i].trajectory.at(k, d) - train[i](k, d)));
      }
    }
    EXPECT_LT(max_diff, 1e-9) << "sequence " << i;
  }
  // Stopping from the callback cancels the stream.
  EXPECT_EQ(
      sim_->GenerateDemonstrations(10, 1, [](const client::SimDemonstration&) { return false; })
          .code(),
      absl::StatusCode::kCancelled);
  EXPECT_EQ(sim_->GenerateDemonstrations(0, 1, nullptr).code(), absl::StatusCode::kInvalidArgument);
}

TEST_F(SimServiceTest, SigtermStopsCleanly) {
  auto channel = grpc::CreateChannel(daemon_->address(), grpc::InsecureChannelCredentials());
  auto health = grpc::health::v1::Health::NewStub(channel);
  grpc::ClientContext context;
  grpc::health::v1::HealthCheckResponse response;
  ASSERT_TRUE(health->Check(&context, grpc::health::v1::HealthCheckRequest(), &response).ok());
  EXPECT_EQ(response.status(), grpc::health::v1::HealthCheckResponse::SERVING);
  daemon_->Signal(SIGTERM);
  EXPECT_EQ(daemon_->Wait(milliseconds(30000)), 0) << daemon_->log();
}

// At the drain timeout, episodes still queued or running stop (before their next frame) instead
// of holding the process until every one has run: six slow episodes on one thread, a 1 s drain.
TEST_F(SimServiceTest, TheDrainTimeoutStopsQueuedAndRunningEpisodes) {
  const std::string dir = MakeTempDir("sim_service_test_");
  DaemonProcess slow(
      kSim, {"serve", "--frame_duration_s=10", "--episode_threads=1", "--drain_timeout=1s"}, dir);
  ASSERT_TRUE(slow.ok()) << slow.log();
  absl::StatusOr<std::unique_ptr<client::Simulator>> sim =
      client::Simulator::Connect(slow.address());
  ASSERT_TRUE(sim.ok());
  const client::Trajectory plan = AsPlan(tests_.sequences[0]);
  std::vector<absl::Status> statuses(6);
  std::vector<std::thread> clients;
  for (int i = 0; i < 6; ++i) {
    clients.emplace_back(
        [&, i] { statuses[i] = (*sim)->ExecutePlan(tests_.scenes[0], plan).status(); });
  }
  // The first episode runs, the other five wait for the one thread.
  bool running = false;
  for (int i = 0; i < 1000 * ::glean::testing::kWaitFactor && !running; ++i) {
    running = ::glean::testing::MetricValue(slow.metrics_port(), "glean_sim_queue_length") == 5;
    if (!running) std::this_thread::sleep_for(milliseconds(10));
  }
  EXPECT_TRUE(running);
  slow.Signal(SIGTERM);
  // Six episodes of 800,000 physics steps each would hold it for many seconds; what tells a drain
  // that stopped them from one that ran them all is the statuses below, not how long it took,
  // so the wait is as generous as a busy machine needs.
  EXPECT_EQ(slow.Wait(milliseconds(60000 * ::glean::testing::kWaitFactor)), 0) << slow.log();
  for (std::thread& t : clients) t.join();
  // An episode may still end within the drain; the queued ones cannot all have.
  int stopped = 0;
  for (const absl::Status& s : statuses) {
    EXPECT_TRUE(s.ok() || s.code() == absl::StatusCode::kUnavailable) << s;
    stopped += s.code() == absl::StatusCode::kUnavailable;
  }
  EXPECT_GE(stopped, 3);
  EXPECT_TRUE(absl::StrContains(slow.log(), "stopped before frame")) << slow.log();
}

// An episode whose client gave up (its deadline passed) is not simulated on: queued, it never
// starts; running (should it have come first), it stops before its next frame.
TEST_F(SimServiceTest, AnEpisodeWhoseClientLeftIsNotSimulatedOn) {
  const std::string dir = MakeTempDir("sim_service_test_");
  DaemonProcess slow(kSim, {"serve", "--frame_duration_s=2", "--episode_threads=1"}, dir);
  ASSERT_TRUE(slow.ok()) << slow.log();
  absl::StatusOr<std::unique_ptr<client::Simulator>> patient =
      client::Simulator::Connect(slow.address());
  client::ConnectionOptions hasty_options;
  hasty_options.deadline = absl::Milliseconds(300);
  absl::StatusOr<std::unique_ptr<client::Simulator>> hasty =
      client::Simulator::Connect(slow.address(), hasty_options);
  ASSERT_TRUE(patient.ok() && hasty.ok());
  const client::Trajectory plan = AsPlan(tests_.sequences[0]);
  absl::Status first;
  std::thread running([&] { first = (*patient)->ExecutePlan(tests_.scenes[0], plan).status(); });
  EXPECT_EQ((*hasty)->ExecutePlan(tests_.scenes[0], plan).status().code(),
            absl::StatusCode::kDeadlineExceeded);
  running.join();
  EXPECT_TRUE(first.ok()) << first;
  bool skipped = false;
  for (int i = 0; i < 1000 * ::glean::testing::kWaitFactor && !skipped; ++i) {
    skipped = absl::StrContains(slow.log(), "the client left; the episode stopped before frame");
    if (!skipped) std::this_thread::sleep_for(milliseconds(10));
  }
  EXPECT_TRUE(skipped) << slow.log();
}

// A long GenerateDemonstrations shares the episode thread: an ExecutePlan sent meanwhile runs
// after the demonstration in progress, not after all of them.
TEST_F(SimServiceTest, ALongDemonstrationRequestLetsEpisodesThrough) {
  const std::string dir = MakeTempDir("sim_service_test_");
  DaemonProcess one_thread(kSim, {"serve", "--episode_threads=1"}, dir);
  ASSERT_TRUE(one_thread.ok()) << one_thread.log();
  absl::StatusOr<std::unique_ptr<client::Simulator>> sim =
      client::Simulator::Connect(one_thread.address());
  ASSERT_TRUE(sim.ok());
  constexpr int kCount = 400;
  std::atomic<int> received{0};
  std::atomic<bool> stop{false};
  absl::Status demonstrations;
  std::thread generating([&] {
    demonstrations =
        (*sim)->GenerateDemonstrations(kCount, 7, [&](const client::SimDemonstration&) {
          ++received;
          return !stop.load();
        });
  });
  for (int i = 0; i < 3000 * ::glean::testing::kWaitFactor && received.load() == 0; ++i) {
    std::this_thread::sleep_for(milliseconds(10));
  }
  ASSERT_GT(received.load(), 0);
  const absl::Status executed =
      (*sim)->ExecutePlan(tests_.scenes[0], AsPlan(tests_.sequences[0])).status();
  EXPECT_TRUE(executed.ok()) << executed;
  EXPECT_LT(received.load(), kCount) << "the episode waited for every demonstration";
  stop.store(true);
  generating.join();
  EXPECT_EQ(demonstrations.code(), absl::StatusCode::kCancelled) << demonstrations;
}

// glean-sim has nothing to reload: SIGHUP is logged and it goes on serving (SIGHUP's default
// action would kill it, with no drain), then drains on SIGTERM as usual.
TEST_F(SimServiceTest, SighupLeavesItServing) {
  daemon_->Signal(SIGHUP);
  bool logged = false;
  for (int i = 0; i < 500 * ::glean::testing::kWaitFactor && !logged; ++i) {
    logged = absl::StrContains(daemon_->log(), "SIGHUP");
    if (!logged) std::this_thread::sleep_for(milliseconds(10));
  }
  EXPECT_TRUE(logged) << daemon_->log();
  EXPECT_EQ(daemon_->Wait(milliseconds(100)), -1) << "glean-sim exited on SIGHUP";
  absl::StatusOr<client::SimulatorInfo> info = sim_->Describe();
  EXPECT_TRUE(info.ok()) << info.status();
  daemon_->Signal(SIGTERM);
  EXPECT_EQ(daemon_->Wait(milliseconds(30000)), 0) << daemon_->log();
}

}  // namespace
}  // namespace glean
