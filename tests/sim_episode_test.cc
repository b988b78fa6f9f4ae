// Stepped episodes (Simulator.RunEpisode) over the real glean-sim on 127.0.0.1, through the
// client library: the same report as ExecutePlan, perturbations, pacing, and every way an
// episode ends (finish, cancel, idle timeout, max_episodes, SIGTERM, bad input).
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "absl/strings/match.h"
#include "absl/time/clock.h"
#include "client/episode_session.h"
#include "client/simulator_client.h"
#include "gtest/gtest.h"
#include "sim/arm_dataset.h"
#include "sim/ik.h"
#include "tests/testing/daemon_process.h"
#include "tests/testing/metric_value.h"
#include "tests/testing/status_testing.h"
#include "tests/testing/temp_dir.h"

namespace glean {
namespace {

using ::glean::testing::DaemonProcess;
using ::glean::testing::HasError;
using ::glean::testing::MakeTempDir;
using ::glean::testing::MetricValue;
using std::chrono::milliseconds;

const std::string kSim = GLEAN_BIN_DIR "/glean-sim";

// The shipped demonstrations of the authors' spread, as client types.
struct Demo {
  client::SimScene scene;
  client::Trajectory plan;
  int grasp_frame = 0;
  std::vector<double> Commands(int k) const {
    const auto row = plan.values.begin() + static_cast<long>(k) * plan.dims();
    return std::vector<double>(row, row + 8);
  }
};

std::vector<Demo> LoadDemos() {
  absl::StatusOr<std::vector<sim::ArmSequence>> seqs =
      sim::ReadArmDataset(GLEAN_SOURCE_DIR "/data/arm_refspread", "test");
  EXPECT_TRUE(seqs.ok()) << seqs.status();
  std::vector<Demo> demos;
  for (const sim::ArmSequence& s : *seqs) {
    Demo d;
    for (const auto& b : s.scene.block_xy_cm) d.scene.blocks_cm.emplace_back(b.x(), b.y());
    for (const auto& c : s.scene.disc_xy_cm) d.scene.discs_cm.emplace_back(c.x(), c.y());
    d.scene.task_block = s.scene.task.block;
    d.scene.task_disc = s.scene.task.disc;
    d.plan.steps = static_cast<int>(s.frames.rows());
    for (int j = 0; j < s.frames.cols(); ++j) d.plan.names.push_back(sim::kDimNames[j]);
    d.plan.units.assign(d.plan.names.size(), "");
    for (int k = 0; k < s.frames.rows(); ++k) {
      for (int j = 0; j < s.frames.cols(); ++j) d.plan.values.push_back(s.frames(k, j));
    }
    d.grasp_frame = s.grasp_frame;
    demos.push_back(std::move(d));
  }
  return demos;
}

// The 8 commands (joints, gripper closed) that put the gripper, pointing down as at home, at a
// point: IK from the last solution.
class JointVectorCommand {
 public:
  JointVectorCommand(const sim::ArmModel& arm, const sim::IkOptions& ik)
      : arm_(arm), ik_(ik), q_(ik.rest_rad), rotation_(arm.GripperPose(ik.rest_rad).rotation) {}
  std::vector<double> At(const Eigen::Vector3d& position_m) {
    sim::Pose target;
    target.position_m = position_m;
    target.rotation = rotation_;
    q_ = sim::SolveIk(arm_, target, q_, ik_).q_rad;
    const sim::JointVector deg = sim::RadToDeg(q_);
    std::vector<double> command(deg.data(), deg.data() + deg.size());
    command.push_back(0);  // the gripper closed
    return command;
  }

 private:
  const sim::ArmModel& arm_;
  const sim::IkOptions ik_;
  sim::JointVector q_;
  const Eigen::Matrix3d rotation_;
};

class SimEpisodeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    demos_ = LoadDemos();
    ASSERT_GE(demos_.size(), 2u);
  }

  // Starts glean-sim serve with `flags` and connects to it.
  void Serve(std::vector<std::string> flags) {
    flags.insert(flags.begin(), "serve");
    daemon_ = std::make_unique<DaemonProcess>(kSim, flags, MakeTempDir("sim_episode_test_"));
    ASSERT_TRUE(daemon_->ok()) << daemon_->log();
    absl::StatusOr<std::unique_ptr<client::Simulator>> sim =
        client::Simulator::Connect(daemon_->address());
    ASSERT_TRUE(sim.ok());
    sim_ = *std::move(sim);
  }

  absl::StatusOr<std::unique_ptr<client::EpisodeSession>> Start(const Demo& d,
                                                                client::EpisodeSettings s = {}) {
    s.first_command = d.Commands(0);
    return sim_->StartEpisode(d.scene, s);
  }

  double OpenEpisodes() { return MetricValue(daemon_->metrics_port(), "glean_sim_episodes"); }

  // Waits (at most 5 s) until no stepped episode is open.
  bool AllEpisodesEnd() {
    for (int i = 0; i < 500; ++i) {
      if (OpenEpisodes() == 0) return true;
      std::this_thread::sleep_for(milliseconds(10));
    }
    return false;
  }

  std::vector<Demo> demos_;
  std::unique_ptr<DaemonProcess> daemon_;
  std::unique_ptr<client::Simulator> sim_;
};

void ExpectSameReport(const client::EpisodeReport& a, const client::EpisodeReport& b) {
  EXPECT_EQ(a.success, b.success);
  EXPECT_EQ(a.placement_error_cm, b.placement_error_cm);  // bit for bit
  ASSERT_EQ(a.blocks.size(), b.blocks.size());
  for (size_t i = 0; i < a.blocks.size(); ++i) {
    EXPECT_EQ(a.blocks[i].x_cm, b.blocks[i].x_cm);
    EXPECT_EQ(a.blocks[i].y_cm, b.blocks[i].y_cm);
    EXPECT_EQ(a.blocks[i].z_cm, b.blocks[i].z_cm);
    EXPECT_EQ(a.blocks[i].tilt_deg, b.blocks[i].tilt_deg);
  }
  ASSERT_EQ(a.grasps.size(), b.grasps.size());
  for (size_t i = 0; i < a.grasps.size(); ++i) EXPECT_EQ(a.grasps[i].frame, b.grasps[i].frame);
  EXPECT_EQ(a.failures.size(), b.failures.size());
  EXPECT_EQ(a.simulated_time_s, b.simulated_time_s);
  EXPECT_EQ(a.frames.values, b.frames.values);
  ASSERT_EQ(a.perturbations.size(), b.perturbations.size());
  for (size_t i = 0; i < a.perturbations.size(); ++i) {
    EXPECT_EQ(a.perturbations[i].applied, b.perturbations[i].applied);
  }
}

TEST_F(SimEpisodeTest, SteppingADemonstrationReachesExecutePlansReportBitForBit) {
  Serve({});
  for (int i = 0; i < 2; ++i) {
    const Demo& d = demos_[i];
    absl::StatusOr<client::EpisodeReport> whole = sim_->ExecutePlan(d.scene, d.plan, true);
    ASSERT_TRUE(whole.ok()) << whole.status();
    client::EpisodeSettings s;
    s.record_frames = true;
    absl::StatusOr<std::unique_ptr<client::EpisodeSession>> e = Start(d, s);
    ASSERT_TRUE(e.ok()) << e.status();
    const std::vector<double>& v = whole->frames.values;
    EXPECT_EQ((*e)->last_frame().values, std::vector<double>(v.begin(), v.begin() + 17));
    for (int k = 1; k < d.plan.steps; ++k) {
      absl::StatusOr<client::ObservedFrame> f = (*e)->Step(d.Commands(k));
      ASSERT_TRUE(f.ok()) << f.status();
      EXPECT_EQ(f->frame, k);
      EXPECT_FALSE(f->late);
      EXPECT_EQ(f->values, std::vector<double>(v.begin() + 17 * k, v.begin() + 17 * (k + 1)));
    }
    absl::StatusOr<client::EpisodeReport> stepped = (*e)->Finish();
    ASSERT_TRUE(stepped.ok()) << stepped.status();
    EXPECT_TRUE(stepped->success);
    ExpectSameReport(*whole, *stepped);
    EXPECT_EQ(stepped->late_steps, 0);
  }
  EXPECT_TRUE(AllEpisodesEnd());
  EXPECT_EQ(
      MetricValue(daemon_->metrics_port(), "glean_sim_stepped_episodes_total{outcome=\"success\"}"),
      2);
}

// A controller in closed loop with the real glean-sim: it brings the closed gripper down to 0.3
// cm over block 1's top near its -x edge, then at every frame commands a point 0.3 cm further
// along +x from where it observes the gripper, sinking 1 cm over 9 cm, so the fingertips graze
// the top. With the slide rule the gripper gets past the block; with the old rule (asked for on
// the request) it stalls on the top face and never does.
TEST_F(SimEpisodeTest, AClosedLoopGrazeSlidesOverABlockWhereTheOldRuleStalls) {
  Serve({"--port=0", "--metrics_address=127.0.0.1:0"});
  const sim::ArmModel arm;
  const Demo& d = demos_[0];
  const double top_m = (sim::Table().top_z_cm + sim::kBlockSizeCm) / 100;
  const Eigen::Vector3d start(d.scene.blocks_cm[1].first / 100 - 0.01,
                              d.scene.blocks_cm[1].second / 100,
                              top_m + arm.gripper().tip_below_centre_m + 0.003);
  const double end_x = start.x() + 0.09;
  auto run = [&](client::ContactRule rule) {
    client::EpisodeSettings settings;
    settings.contact_rule = rule;
    sim::IkOptions ik;
    ik.rest_rad = sim::DegToRad(arm.home_deg());
    JointVectorCommand command(arm, ik);
    settings.first_command = command.At(arm.GripperPose(ik.rest_rad).position_m);
    absl::StatusOr<std::unique_ptr<client::EpisodeSession>> episode =
        sim_->StartEpisode(d.scene, settings);
    EXPECT_TRUE(episode.ok()) << episode.status();
    const Eigen::Vector3d home = arm.GripperPose(ik.rest_rad).position_m;
    const Eigen::Vector3d above = start + Eigen::Vector3d(0, 0, 0.08);
    double last_x = 0;
    for (int k = 1; k < sim::kPlanFrames && episode.ok(); ++k) {
      Eigen::Vector3d target;
      if (k < 20) {
        target = home + (k / 19.0) * (above - home);
      } else if (k < 30) {
        target = above + ((k - 19) / 10.0) * (start - above);
      } else {  // closed loop: from where the gripper is observed
        const double x = std::min(end_x, last_x + 0.003);
        target = {x, start.y(), start.z() - 0.01 * (x - start.x()) / 0.09};
      }
      absl::StatusOr<client::ObservedFrame> frame = (*episode)->Step(command.At(target));
      EXPECT_TRUE(frame.ok()) << frame.status();
      if (!frame.ok()) break;
      last_x = frame->values[sim::kGripperXyzDim] / 100;
    }
    absl::StatusOr<client::EpisodeReport> report = (*episode)->Finish();
    EXPECT_TRUE(report.ok()) << report.status();
    bool hit_block = false;
    for (const client::EpisodeFailure& f :
         report.ok() ? report->failures : std::vector<client::EpisodeFailure>{}) {
      hit_block = hit_block || f.kind == "hit_block";
    }
    return std::make_pair(last_x, hit_block);
  };
  const auto [slid_x, slid_hit] = run(client::ContactRule::kSlide);
  EXPECT_GT(slid_x, end_x - 0.01);
  EXPECT_FALSE(slid_hit);
  const auto [stalled_x, stalled_hit] = run(client::ContactRule::kStall);
  EXPECT_LT(stalled_x, start.x() + 0.035);  // still over the block's top
  EXPECT_TRUE(stalled_hit);
}

TEST_F(SimEpisodeTest, APerturbationAppliesIdenticallyInBothWays) {
  Serve({});
  const Demo& d = demos_[0];
  ASSERT_GT(d.grasp_frame, 8);
  const std::vector<client::Perturbation> moved = {{8, d.scene.task_block, 3, 0}};
  absl::StatusOr<client::EpisodeReport> whole = sim_->ExecutePlan(d.scene, d.plan, true, moved);
  ASSERT_TRUE(whole.ok()) << whole.status();
  ASSERT_EQ(whole->perturbations.size(), 1u);
  EXPECT_TRUE(whole->perturbations[0].applied) << whole->perturbations[0].not_applied_because;
  client::EpisodeSettings s;
  s.record_frames = true;
  s.perturbations = moved;
  absl::StatusOr<std::unique_ptr<client::EpisodeSession>> e = Start(d, s);
  ASSERT_TRUE(e.ok()) << e.status();
  const int x = 11 + 3 * d.scene.task_block;
  double x_before = 0;
  for (int k = 1; k < d.plan.steps; ++k) {
    absl::StatusOr<client::ObservedFrame> f = (*e)->Step(d.Commands(k));
    ASSERT_TRUE(f.ok()) << f.status();
    if (k == 7) x_before = f->values[x];
    if (k == 8) {
      EXPECT_NEAR(f->values[x] - x_before, 3, 1e-6);
    }
  }
  absl::StatusOr<client::EpisodeReport> stepped = (*e)->Finish();
  ASSERT_TRUE(stepped.ok()) << stepped.status();
  ExpectSameReport(*whole, *stepped);
}

TEST_F(SimEpisodeTest, CancelAndADroppedSessionFreeTheEpisode) {
  Serve({});
  absl::StatusOr<std::unique_ptr<client::EpisodeSession>> a = Start(demos_[0]);
  absl::StatusOr<std::unique_ptr<client::EpisodeSession>> b = Start(demos_[1]);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_TRUE((*a)->Step(demos_[0].Commands(1)).ok());
  EXPECT_EQ(OpenEpisodes(), 2);
  (*a)->Cancel();
  EXPECT_TRUE(HasError((*a)->Step(demos_[0].Commands(2)).status(),
                       absl::StatusCode::kInvalidArgument, {"ended"}));
  b->reset();  // the client's context is gone without a word
  EXPECT_TRUE(AllEpisodesEnd());
  EXPECT_EQ(MetricValue(daemon_->metrics_port(),
                        "glean_sim_stepped_episodes_total{outcome=\"cancelled\"}"),
            2);
}

TEST_F(SimEpisodeTest, AClientDeadlineEndsTheEpisode) {
  Serve({});
  client::EpisodeSettings s;
  s.deadline = absl::Milliseconds(500);
  absl::StatusOr<std::unique_ptr<client::EpisodeSession>> e = Start(demos_[0], s);
  ASSERT_TRUE(e.ok()) << e.status();
  std::this_thread::sleep_for(milliseconds(700));
  EXPECT_EQ((*e)->Step(demos_[0].Commands(1)).status().code(), absl::StatusCode::kDeadlineExceeded);
  EXPECT_TRUE(AllEpisodesEnd());
}

TEST_F(SimEpisodeTest, AnIdleEpisodeTimesOut) {
  Serve({"--episode_idle_timeout=300ms"});
  absl::StatusOr<std::unique_ptr<client::EpisodeSession>> e = Start(demos_[0]);
  ASSERT_TRUE(e.ok()) << e.status();
  std::this_thread::sleep_for(milliseconds(800));
  EXPECT_TRUE(AllEpisodesEnd());
  EXPECT_TRUE(HasError((*e)->Step(demos_[0].Commands(1)).status(),
                       absl::StatusCode::kDeadlineExceeded, {"episode_idle_timeout", "frame 0"}));
}

TEST_F(SimEpisodeTest, MaxEpisodesAreOpenAtOnce) {
  Serve({"--max_episodes=2"});
  absl::StatusOr<std::unique_ptr<client::EpisodeSession>> a = Start(demos_[0]);
  absl::StatusOr<std::unique_ptr<client::EpisodeSession>> b = Start(demos_[1]);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_TRUE(
      HasError(Start(demos_[0]).status(), absl::StatusCode::kResourceExhausted, {"max_episodes"}));
  (*a)->Cancel();
  absl::StatusOr<std::unique_ptr<client::EpisodeSession>> c;
  for (int i = 0; i < 100; ++i) {  // the freed thread is back within moments
    c = Start(demos_[0]);
    if (c.ok()) break;
    std::this_thread::sleep_for(milliseconds(20));
  }
  EXPECT_TRUE(c.ok()) << c.status();
}

TEST_F(SimEpisodeTest, SigtermMidEpisodeDrainsThenEndsIt) {
  Serve({"--drain_timeout=1s"});
  absl::StatusOr<std::unique_ptr<client::EpisodeSession>> e = Start(demos_[0]);
  ASSERT_TRUE(e.ok()) << e.status();
  ASSERT_TRUE((*e)->Step(demos_[0].Commands(1)).ok());
  daemon_->Signal(SIGTERM);
  std::this_thread::sleep_for(milliseconds(200));
  // Within the drain timeout the open episode still steps; new ones are refused.
  EXPECT_TRUE((*e)->Step(demos_[0].Commands(2)).ok());
  EXPECT_EQ(Start(demos_[1]).status().code(), absl::StatusCode::kUnavailable);
  std::this_thread::sleep_for(milliseconds(1500));
  EXPECT_TRUE(HasError((*e)->Step(demos_[0].Commands(3)).status(), absl::StatusCode::kUnavailable,
                       {"shutting down", "frame 2"}));
  EXPECT_EQ(daemon_->Wait(milliseconds(30000)), 0) << daemon_->log();
}

TEST_F(SimEpisodeTest, BadInputIsRefusedNamingTheFieldAndTheValue) {
  Serve({});
  const Demo& d = demos_[0];
  auto step_error = [&](std::vector<double> commands) {
    absl::StatusOr<std::unique_ptr<client::EpisodeSession>> e = Start(d);
    EXPECT_TRUE(e.ok());
    return (*e)->Step(commands).status();
  };
  std::vector<double> c = d.Commands(1);
  EXPECT_TRUE(HasError(step_error({c.begin(), c.begin() + 7}), absl::StatusCode::kInvalidArgument,
                       {"step.command has 7 values, need 8"}));
  c[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(HasError(step_error(c), absl::StatusCode::kInvalidArgument,
                       {"step.command[3] (joint_3) = nan", "not finite"}));
  c = d.Commands(1);
  c[0] = 1e9;
  EXPECT_TRUE(HasError(step_error(c), absl::StatusCode::kInvalidArgument,
                       {"step.command[0] (joint_0) = 1e+09", "limits"}));
  c = d.Commands(1);
  c[7] = -5;
  EXPECT_TRUE(HasError(step_error(c), absl::StatusCode::kInvalidArgument,
                       {"step.command[7] (gripper) = -5"}));

  client::EpisodeSettings s;
  s.frames = 2;
  absl::StatusOr<std::unique_ptr<client::EpisodeSession>> e = Start(d, s);
  ASSERT_TRUE(e.ok()) << e.status();
  ASSERT_TRUE((*e)->Step(d.Commands(1)).ok());
  EXPECT_TRUE(HasError((*e)->Step(d.Commands(2)).status(), absl::StatusCode::kInvalidArgument,
                       {"frame 2", "2 frames"}));

  s = {};
  s.perturbations = {{80, 0, 1, 0}};
  EXPECT_TRUE(HasError(Start(d, s).status(), absl::StatusCode::kInvalidArgument,
                       {"start.perturbations[0].frame = 80", "0..79"}));
  s.perturbations = {{8, 2, 1, 0}};
  EXPECT_TRUE(HasError(Start(d, s).status(), absl::StatusCode::kInvalidArgument,
                       {"start.perturbations[0].block = 2"}));
  s.perturbations = {{8, 0, std::numeric_limits<double>::quiet_NaN(), 0}};
  EXPECT_TRUE(HasError(Start(d, s).status(), absl::StatusCode::kInvalidArgument,
                       {"start.perturbations[0].dx_cm = nan"}));
  s = {};
  s.first_command = {1, 2, 3};
  EXPECT_TRUE(HasError(sim_->StartEpisode(d.scene, s).status(), absl::StatusCode::kInvalidArgument,
                       {"start.first_command has 3 values"}));
  client::SimScene bad = d.scene;
  bad.blocks_cm[0].first = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(HasError(Start({bad, d.plan, 0}).status(), absl::StatusCode::kInvalidArgument,
                       {"scene.block[0]"}));
  EXPECT_TRUE(HasError(sim_->ExecutePlan(d.scene, d.plan, false, {{8, 5, 1, 0}}).status(),
                       absl::StatusCode::kInvalidArgument, {"perturbations[0].block = 5"}));
  EXPECT_TRUE(AllEpisodesEnd());
}

TEST_F(SimEpisodeTest, RealTimePacesFramesAndCountsLateSteps) {
  Serve({"--real_time"});
  const Demo& d = demos_[0];
  client::EpisodeSettings s;
  s.frames = 8;
  s.frame_duration_s = 0.05;
  absl::StatusOr<std::unique_ptr<client::EpisodeSession>> e = Start(d, s);
  ASSERT_TRUE(e.ok()) << e.status();
  const absl::Time start = absl::Now();
  for (int k = 1; k < 5; ++k) {
    absl::StatusOr<client::ObservedFrame> f = (*e)->Step(d.Commands(k));
    ASSERT_TRUE(f.ok()) << f.status();
    EXPECT_FALSE(f->late) << k;
    // Frame k is not answered before its time.
    EXPECT_GE(absl::ToDoubleSeconds(absl::Now() - start), 0.05 * k - 0.02) << k;
  }
  std::this_thread::sleep_for(milliseconds(150));  // frame 5 was due 50 ms after frame 4
  absl::StatusOr<client::ObservedFrame> f = (*e)->Step(d.Commands(5));
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_TRUE(f->late);
  absl::StatusOr<client::EpisodeReport> r = (*e)->Finish();
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->late_steps, 1);
  EXPECT_EQ(MetricValue(daemon_->metrics_port(), "glean_sim_late_steps_total"), 1);
}

}  // namespace
}  // namespace glean
