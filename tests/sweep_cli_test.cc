// `glean sweep` as a user runs it, on the real binary with the local backend: every trial trained
// and scored, the report, the winner installed with its provenance, results that do not depend on
// how many trials run at a time, failed trials named with their logs, and --resume running only
// what is left.
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "base/atomic_file.h"
#include "glean/v1/model.pb.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "models/io/model_file.h"
#include "models/io/text_proto.h"
#include "tests/testing/daemon_process.h"
#include "tests/testing/glean_process.h"
#include "tests/testing/sanitized.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/tiny_sweep.h"

namespace glean {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

// Canonical (the sweep names its directory by its real path in messages).
std::string TempDir() { return testing::MakeTempDir("sweep_cli_"); }

testing::Finished Sweep(const std::string& dir, std::vector<std::string> args) {
  args.insert(args.begin(), "sweep");
  static int run = 0;
  return testing::RunBinary("glean", args, absl::StrCat(dir, "/run", run++, ".log"));
}

bool Exists(const std::string& path) { return ::access(path.c_str(), F_OK) == 0; }

// The report.csv rows of trials marked as the winner.
std::vector<std::string> Winners(const std::string& csv) {
  std::vector<std::string> out;
  for (absl::string_view line : absl::StrSplit(csv, '\n', absl::SkipEmpty())) {
    if (absl::EndsWith(line, ",1")) out.emplace_back(line);
  }
  return out;
}

TEST(SweepCliTest, RunsEveryTrialReportsAndInstallsTheWinnerWithItsProvenance) {
  const std::string dir = TempDir();
  const std::string config = testing::WriteTinySweep(dir);
  const std::string repo = dir + "/repo";
  auto run = Sweep(dir, {"--config", config, "--out", dir + "/out", "--install", repo + "/chosen"});
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_THAT(run.output, HasSubstr("4 trials, 0 scored, 4 to run"));
  EXPECT_THAT(run.output, HasSubstr("trials 4/4"));  // the progress line
  for (const char* f : {"report.md", "report.csv", "report.json", "validation.svg"}) {
    EXPECT_TRUE(Exists(dir + "/out/" + f)) << f;
  }
  const std::string csv = ReadFile(dir + "/out/report.csv").value();
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5) << csv;
  ASSERT_EQ(Winners(csv).size(), 1u) << csv;
  const std::string winner_trial = Winners(csv)[0].substr(0, Winners(csv)[0].find(','));
  const std::string md = ReadFile(dir + "/out/report.md").value();
  EXPECT_THAT(md, HasSubstr("**Criterion**: lowest mean validation RMSE"));
  EXPECT_THAT(md, HasSubstr("**Winner**: trial " + winner_trial));
  EXPECT_THAT(md, HasSubstr("paper intermediate (w1 = 0.01): between setting 0"));
  EXPECT_THAT(ReadFile(dir + "/out/validation.svg").value(), HasSubstr("<svg"));

  auto model = models::ReadModelFile(repo + "/chosen/1/model.pb");
  ASSERT_TRUE(model.ok()) << model.status();
  EXPECT_EQ(model->name, "chosen");
  EXPECT_THAT(model->provenance.sweep.sweep_id, ::testing::StartsWith("tiny-"));
  EXPECT_THAT(md, HasSubstr(model->provenance.sweep.sweep_id));
  EXPECT_EQ(absl::StrCat(model->provenance.sweep.trial), winner_trial);
  EXPECT_THAT(model->provenance.sweep.grid, HasSubstr("w1 in {0.001, 0.1}"));
  EXPECT_THAT(model->provenance.sweep.why, HasSubstr("RMSE"));
  EXPECT_TRUE(Exists(repo + "/chosen/1/config.textproto"));

  // The sweep is done: running it again is refused without --resume, and with it only reports
  // and installs the next version.
  auto again = Sweep(dir, {"--config", config, "--out", dir + "/out"});
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_THAT(again.output, HasSubstr("--resume continues it"));
  auto resumed = Sweep(
      dir, {"--config", config, "--out", dir + "/out", "--resume", "--install", repo + "/chosen"});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_THAT(resumed.output, HasSubstr("4 scored, 0 to run"));
  EXPECT_TRUE(Exists(repo + "/chosen/2/model.pb"));
  EXPECT_EQ(ReadFile(dir + "/out/report.csv").value(), csv);
}

TEST(SweepCliTest, RefitTrainsTheWinnersSettingOnAllTheDataAndInstallsThat) {
  const std::string dir = TempDir();
  const std::string config = testing::WriteTinySweep(dir);
  const std::string out = dir + "/out", repo = dir + "/repo";
  auto first = Sweep(dir, {"--config", config, "--out", out});
  ASSERT_EQ(first.exit_code, 0) << first.output;
  // The refit is laid out by the sweep only, once it knows the winner.
  auto early = testing::RunBinary("glean", {"sweep-trial", "--out", out, "--trial", "4"},
                                  dir + "/early.log");
  EXPECT_EQ(early.exit_code, 1);
  EXPECT_THAT(early.output, HasSubstr("its refit is laid out by glean sweep --refit"));

  auto run = Sweep(dir, {"--config", config, "--out", out, "--resume", "--refit", "--install",
                         repo + "/chosen"});
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_THAT(run.output, HasSubstr("4 scored, 0 to run"));
  const std::string csv = ReadFile(out + "/report.csv").value();
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5) << csv;  // the trials only
  ASSERT_EQ(Winners(csv).size(), 1u) << csv;
  const std::string winner = Winners(csv)[0].substr(0, Winners(csv)[0].find(','));
  EXPECT_THAT(run.output, HasSubstr("refit of trial " + winner + " on all 60 sequences (trial 4)"));

  // Trial 4 is the winner's setting with the base config's epochs on every sequence.
  const std::string refit_config = ReadFile(out + "/trials/4/config.textproto").value();
  EXPECT_THAT(refit_config, HasSubstr("The refit of trial " + winner));
  EXPECT_THAT(refit_config, HasSubstr("epochs: 1000\n"));
  EXPECT_THAT(refit_config, HasSubstr("train_data: \"../../data/all.npy\""));
  glean::v1::TrainConfig refit_proto, winner_proto;
  ASSERT_TRUE(models::ParseTextProto(refit_config, "refit", &refit_proto).ok());
  ASSERT_TRUE(models::ParseTextProto(
                  ReadFile(absl::StrCat(out, "/trials/", winner, "/config.textproto")).value(),
                  "winner", &winner_proto)
                  .ok());
  EXPECT_EQ(refit_proto.seed(), winner_proto.seed());
  for (int l = 0; l < 2; ++l) {
    EXPECT_EQ(refit_proto.architecture().layers(l).meta_prior(),
              winner_proto.architecture().layers(l).meta_prior());
  }
  auto trial = models::ReadModelFile(absl::StrCat(out, "/trials/", winner, "/train/model.pb"));
  auto model = models::ReadModelFile(repo + "/chosen/1/model.pb");
  ASSERT_TRUE(trial.ok() && model.ok()) << trial.status() << model.status();
  EXPECT_EQ(trial->sequences, 54);
  EXPECT_EQ(model->sequences, 60);
  EXPECT_EQ(model->provenance.epochs, 1000);
  EXPECT_EQ(model->provenance.seed, trial->provenance.seed);
  EXPECT_TRUE(model->provenance.sweep.refit);
  EXPECT_EQ(absl::StrCat(model->provenance.sweep.trial), winner);
  EXPECT_NE(model->weights, trial->weights);
  EXPECT_THAT(ReadFile(repo + "/chosen/1/config.textproto").value(),
              HasSubstr("(the refit of trial " + winner + ")"));

  const std::string md = ReadFile(out + "/report.md").value();
  EXPECT_THAT(md, HasSubstr("## Refit\n\nTrial 4 is the winner's setting (trial " + winner));
  EXPECT_THAT(md, HasSubstr("all 60 sequences, the validation ones included, for 1000 epochs"));
  EXPECT_THAT(ReadFile(out + "/report.json").value(), HasSubstr("\"refit_epochs\": \"1000\""));

  // Done once: a resumed sweep neither trains it again nor changes it.
  auto resumed = Sweep(dir, {"--config", config, "--out", out, "--resume", "--refit", "--install",
                             repo + "/chosen"});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_THAT(resumed.output, Not(HasSubstr("refit of trial")));
  auto again = models::ReadModelFile(repo + "/chosen/2/model.pb");
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_EQ(again->weights, model->weights);

  // A refit laid out for another winner is not silently replaced.
  ASSERT_TRUE(WriteFileAtomically(out + "/trials/4/config.textproto", "# another\n").ok());
  auto other = Sweep(dir, {"--config", config, "--out", out, "--resume", "--refit"});
  EXPECT_EQ(other.exit_code, 1);
  EXPECT_THAT(other.output, HasSubstr("is not the refit of trial " + winner));
}

TEST(SweepCliTest, TheResultsDoNotDependOnHowManyTrialsRunAtATime) {
  const std::string dir = TempDir();
  const std::string config = testing::WriteTinySweep(dir);
  auto one = Sweep(dir, {"--config", config, "--out", dir + "/one", "--jobs", "1"});
  ASSERT_EQ(one.exit_code, 0) << one.output;
  auto two = Sweep(dir, {"--config", config, "--out", dir + "/two", "--jobs", "2"});
  ASSERT_EQ(two.exit_code, 0) << two.output;
  EXPECT_THAT(one.output, HasSubstr("1 at a time"));
  EXPECT_THAT(two.output, HasSubstr("2 at a time"));
  EXPECT_EQ(ReadFile(dir + "/one/report.csv").value(), ReadFile(dir + "/two/report.csv").value());
}

TEST(SweepCliTest, AFailedTrialIsNamedWithItsLogAndResumeRunsOnlyWhatIsLeft) {
  const std::string dir = TempDir();
  const std::string config = testing::WriteTinySweep(dir);
  const std::string out = dir + "/out";
  auto first = Sweep(dir, {"--config", config, "--out", out});
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const std::string csv = ReadFile(out + "/report.csv").value();
  const std::string log0 = ReadFile(out + "/trials/0/log.txt").value();

  // Trial 1 must train again from a broken config; trial 2 lost its model and result but kept
  // its last checkpoint, so it resumes from it.
  const std::string trial1 = out + "/trials/1";
  const std::string good_config = ReadFile(trial1 + "/config.textproto").value();
  ASSERT_EQ(std::system(("rm -rf " + trial1 + "/train " + trial1 + "/result.textproto").c_str()),
            0);
  ASSERT_TRUE(WriteFileAtomically(trial1 + "/config.textproto", "name: 'x' bogus: 1\n").ok());
  const std::string trial2 = out + "/trials/2";
  ASSERT_EQ(::unlink((trial2 + "/result.textproto").c_str()), 0);
  ASSERT_EQ(::unlink((trial2 + "/train/model.pb").c_str()), 0);

  auto failed = Sweep(dir, {"--config", config, "--out", out, "--resume"});
  EXPECT_EQ(failed.exit_code, 1) << failed.output;
  EXPECT_THAT(failed.output, HasSubstr("2 scored, 2 to run"));
  EXPECT_THAT(failed.output, HasSubstr("1 of 2 trials failed"));
  EXPECT_THAT(failed.output, HasSubstr("trial 1: exit 1; " + trial1 + "/log.txt ends:"));
  EXPECT_THAT(failed.output, HasSubstr("bogus"));  // the log's last lines
  EXPECT_THAT(failed.output, Not(HasSubstr("trial 2: exit")));
  EXPECT_TRUE(Exists(trial2 + "/result.textproto"));
  EXPECT_THAT(ReadFile(trial2 + "/log.txt").value(), HasSubstr("resuming"));

  ASSERT_TRUE(WriteFileAtomically(trial1 + "/config.textproto", good_config).ok());
  auto fixed = Sweep(dir, {"--config", config, "--out", out, "--resume"});
  ASSERT_EQ(fixed.exit_code, 0) << fixed.output;
  EXPECT_THAT(fixed.output, HasSubstr("3 scored, 1 to run"));
  EXPECT_EQ(ReadFile(out + "/trials/0/log.txt").value(), log0);  // trial 0 never ran again
  // Retrained and resumed trials give the figures of the first run, bit for bit.
  EXPECT_EQ(ReadFile(out + "/report.csv").value(), csv);
}

TEST(SweepCliTest, AStoppedSweepKeepsItsCheckpointsAndResumesToTheUninterruptedReport) {
  const std::string dir = TempDir();
  // Long enough to be stopped after the first checkpoint (every 100 epochs; 25 under the
  // sanitizers, which train 10-30 times slower), well before the end.
  const bool sanitized = testing::kSanitized;
  const std::string config =
      testing::WriteTinySweep(dir, sanitized ? 100 : 2000, sanitized ? 25 : 100);
  auto whole = Sweep(dir, {"--config", config, "--out", dir + "/whole"});
  ASSERT_EQ(whole.exit_code, 0) << whole.output;

  const std::string out = dir + "/stopped";
  const pid_t sweep =
      testing::SpawnGlean({"sweep", "--config", config, "--out", out}, dir + "/stopped.log");
  // Stop it once both running trials have written their first checkpoint.
  bool checkpointed = false;
  for (int i = 0; i < 600 && !checkpointed; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    checkpointed = Exists(out + "/trials/0/train/checkpoint.pb") &&
                   Exists(out + "/trials/1/train/checkpoint.pb");
  }
  ASSERT_TRUE(checkpointed) << ReadFile(dir + "/stopped.log").value_or("");
  ASSERT_EQ(::kill(sweep, SIGTERM), 0);
  EXPECT_EQ(testing::WaitExit(sweep), 130) << ReadFile(dir + "/stopped.log").value_or("");
  EXPECT_THAT(ReadFile(dir + "/stopped.log").value_or(""), HasSubstr("--resume continues"));
  EXPECT_FALSE(Exists(out + "/trials/0/result.textproto"));

  auto resumed = Sweep(dir, {"--config", config, "--out", out, "--resume"});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_THAT(ReadFile(out + "/trials/0/log.txt").value(), HasSubstr("resuming"));
  EXPECT_EQ(ReadFile(out + "/report.csv").value(), ReadFile(dir + "/whole/report.csv").value());
}

// Arm networks are scored by success in a real glean-sim: each held-out demonstration's plan
// runs in its scene. A few epochs and short plans: the figures are poor, the path is the real one.
TEST(SweepCliTest, ArmTrialsAreScoredBySuccessInGleanSim) {
  const std::string dir = TempDir();
  testing::DaemonProcess sim(GLEAN_BIN_DIR "/glean-sim", {"serve"}, dir);
  ASSERT_TRUE(sim.ok());
  const std::string config = dir + "/arm.textproto";
  ASSERT_TRUE(WriteFileAtomically(config, std::string(testing::kArmSweepHead) +
                                              "meta_prior { grid { values: [0.0004, 0.002] } }\n"
                                              "epochs: 20\n"
                                              "validation { sequences: 2 seed: 1 }\n"
                                              "scoring { runs: 1 iterations: 5 }\n")
                  .ok());
  auto run = Sweep(dir, {"--config", config, "--out", dir + "/out", "--sim", sim.address()});
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::string md = ReadFile(dir + "/out/report.md").value();
  EXPECT_THAT(md, HasSubstr("executes each plan in glean-sim"));
  EXPECT_THAT(md, HasSubstr("**Criterion**: highest validation success in glean-sim"));
  EXPECT_THAT(md, ::testing::AnyOf(HasSubstr("| 0 of 2 |"), HasSubstr("| 1 of 2 |"),
                                   HasSubstr("| 2 of 2 |")));
  const std::string scenes = ReadFile(dir + "/out/data/validation_scenes.csv").value();
  EXPECT_EQ(std::count(scenes.begin(), scenes.end(), '\n'), 3) << scenes;  // header + 2
  // Two trials of one plan each, every plan executed: episodes = plans = 1 per validation scene.
  const std::string csv = ReadFile(dir + "/out/report.csv").value();
  for (absl::string_view line : absl::StrSplit(csv, '\n', absl::SkipEmpty())) {
    if (absl::StartsWith(line, "trial")) continue;
    std::vector<std::string> f = absl::StrSplit(line, ',');
    ASSERT_EQ(f.size(), 15u) << line;
    EXPECT_EQ(f[10], "2") << line;  // plans
    EXPECT_EQ(f[12], "2") << line;  // episodes
  }
}

TEST(SweepCliTest, RefusesBadFlagsNamingTheFlagAndTheValue) {
  const std::string dir = TempDir();
  const std::string config = testing::WriteTinySweep(dir);
  auto backend = Sweep(dir, {"--config", config, "--out", dir + "/o", "--backend", "pbs"});
  EXPECT_EQ(backend.exit_code, 1);
  EXPECT_THAT(backend.output, HasSubstr("--backend = 'pbs'; need 'local' or 'slurm'"));
  auto cpus = Sweep(
      dir, {"--config", config, "--out", dir + "/o", "--backend", "slurm", "--cpus-per-task", "0"});
  EXPECT_THAT(cpus.output, HasSubstr("--cpus-per-task = 0"));
  auto missing = Sweep(dir, {"--config", dir + "/none.textproto", "--out", dir + "/o"});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_THAT(missing.output, HasSubstr("none.textproto"));
  auto install = Sweep(dir, {"--config", config, "--out", dir + "/o2", "--install", "noslash"});
  EXPECT_EQ(install.exit_code, 1);
  EXPECT_THAT(install.output, HasSubstr("--install = 'noslash'; need REPO/NAME"));
  ASSERT_EQ(Sweep(dir, {"--config", config, "--out", dir + "/o3"}).exit_code, 0);
  auto trial = testing::RunBinary("glean", {"sweep-trial", "--out", dir + "/o3", "--trial", "9"},
                                  dir + "/trial.log");
  EXPECT_EQ(trial.exit_code, 1);
  EXPECT_THAT(trial.output, HasSubstr("--trial = 9; sweep tiny-"));
}

}  // namespace
}  // namespace glean
