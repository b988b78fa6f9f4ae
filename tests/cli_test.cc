// The glean CLI as a user runs it, as real processes: train (stopped by SIGTERM and resumed, it
// must end bit-identical to an uninterrupted run), generate, plan and the 2D experiment.
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/match.h"
#include "base/atomic_file.h"
#include "gtest/gtest.h"
#include "models/csv.h"
#include "models/io/model_file.h"
#include "tests/testing/branching_config.h"
#include "tests/testing/sanitized.h"
#include "tests/testing/temp_dir.h"

namespace glean {
namespace {

using ::glean::testing::MakeTempDir;

const std::string kGlean = GLEAN_BIN_DIR "/glean";

std::string WriteConfig(const std::string& dir, int epochs, int checkpoint_interval = 200) {
  const std::string path = dir + "/tiny.textproto";
  const std::string interval = std::to_string(checkpoint_interval);
  const std::string text = std::string(::glean::testing::kBranchingConfigHead) +
                           "seed: 11\n"
                           "checkpoint_interval: " +
                           interval +
                           "\n"
                           "progress_interval: " +
                           interval +
                           "\n"
                           "train_data: \"" GLEAN_SOURCE_DIR
                           "/data/branching_path/train/path_2g_60_softmax10.npy\"\n"
                           "epochs: " +
                           std::to_string(epochs) + "\n";
  EXPECT_TRUE(WriteFileAtomically(path, text).ok());
  return path;
}

// Runs `args` as a child process; with `stderr_path` its stderr goes to that file.
pid_t Spawn(const std::vector<std::string>& args, const std::string& stderr_path = "") {
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (!stderr_path.empty()) {
      const int fd = ::open(stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd < 0 || ::dup2(fd, 2) < 0) ::_exit(126);
    }
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

int Wait(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

int RunToExit(const std::vector<std::string>& args) { return Wait(Spawn(args)); }

bool Exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

// Resumes the stopped run in <dir>/parts and expects it to end bit-identical to the run in
// <dir>/whole that was never stopped: weights, A and the final loss, both after `epochs`.
void ExpectResumeEndsAsTheWholeRun(const std::string& config, const std::string& dir, int epochs) {
  ASSERT_EQ(RunToExit({kGlean, "train", "--config", config, "--out", dir + "/parts", "--resume",
                       "--threads", "2"}),
            0);
  auto whole = models::ReadModelFile(dir + "/whole/model.pb");
  auto parts = models::ReadModelFile(dir + "/parts/model.pb");
  ASSERT_TRUE(whole.ok() && parts.ok());
  EXPECT_EQ(whole->provenance.epochs, epochs);
  EXPECT_EQ(parts->provenance.epochs, epochs);
  EXPECT_EQ(whole->weights, parts->weights);
  for (size_t l = 0; l < whole->a.size(); ++l)
    EXPECT_EQ(whole->a[l], parts->a[l]) << "A of layer " << l + 1;
  EXPECT_EQ(whole->provenance.final_reconstruction, parts->provenance.final_reconstruction);
}

TEST(TrainCliTest, StoppedAndResumedEndsBitIdentical) {
  const std::string dir = MakeTempDir("train_cli_");
  // Long enough that SIGTERM, sent at the first checkpoint (epoch 200; 50 under the sanitizers,
  // which train 10-30 times slower), lands mid-run.
  const bool sanitized = ::glean::testing::kSanitized;
  const int epochs = sanitized ? 150 : 3000;
  const std::string config = WriteConfig(dir, epochs, sanitized ? 50 : 200);
  ASSERT_EQ(
      RunToExit({kGlean, "train", "--config", config, "--out", dir + "/whole", "--threads", "2"}),
      0);

  const pid_t pid =
      Spawn({kGlean, "train", "--config", config, "--out", dir + "/parts", "--threads", "1"});
  for (int i = 0; i < 3000 * ::glean::testing::kWaitFactor && !Exists(dir + "/parts/checkpoint.pb");
       ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(Exists(dir + "/parts/checkpoint.pb")) << "no first checkpoint";
  ::kill(pid, SIGTERM);
  EXPECT_EQ(Wait(pid), 130) << "a stopped run exits 130 after writing its checkpoint";
  auto bytes = ReadFile(dir + "/parts/checkpoint.pb");
  ASSERT_TRUE(bytes.ok());
  auto stopped = models::ParseCheckpoint(*bytes);
  ASSERT_TRUE(stopped.ok()) << stopped.status();
  EXPECT_LT(stopped->state.epoch, epochs);
  EXPECT_FALSE(Exists(dir + "/parts/model.pb"));

  ExpectResumeEndsAsTheWholeRun(config, dir, epochs);
}

// One wide layer, so that an epoch takes long enough (about a second) to be stopped inside; a
// third as wide (a ninth of the work) under a sanitizer.
std::string WriteWideConfig(const std::string& dir, int epochs) {
  const std::string path = dir + "/wide.textproto";
  const std::string neurons = ::glean::testing::kSanitized ? "512" : "1536";
  const std::string text =
      "name: \"wide\"\n"
      "architecture {\n"
      "  layers { neurons: " +
      neurons +
      " z_units: 2 tau: 4 meta_prior: 0.01 }\n"
      "  w_init: 0.01\n"
      "  timesteps: 30\n"
      "  dims { name: \"x\" min: 0 max: 1 sigma: 0.005 bins: 10 }\n"
      "  dims { name: \"y\" min: 0 max: 1 sigma: 0.005 bins: 10 }\n"
      "}\n"
      "learning_rate: 0.001\n"
      "dropout: 0.5\n"
      "seed: 5\n"
      "checkpoint_interval: 1\n"
      "progress_interval: 1\n"
      "train_data: \"" GLEAN_SOURCE_DIR
      "/data/branching_path/train/path_2g_60_softmax10.npy\"\n"
      "epochs: " +
      std::to_string(epochs) + "\n";
  EXPECT_TRUE(WriteFileAtomically(path, text).ok());
  return path;
}

// SIGTERM just after epoch 1's checkpoint lands inside epoch 2: the run stops there without
// finishing it, keeps epoch 1's checkpoint as it is, and a resume repeats epoch 2 exactly.
TEST(TrainCliTest, StoppedInsideAnEpochKeepsTheLastWholeOne) {
  const std::string dir = MakeTempDir("train_cli_");
  const std::string config = WriteWideConfig(dir, 2);
  ASSERT_EQ(
      RunToExit({kGlean, "train", "--config", config, "--out", dir + "/whole", "--threads", "2"}),
      0);

  const std::string checkpoint = dir + "/parts/checkpoint.pb";
  const pid_t pid =
      Spawn({kGlean, "train", "--config", config, "--out", dir + "/parts", "--threads", "2"},
            dir + "/stderr.txt");
  for (int i = 0; i < 6000 * ::glean::testing::kWaitFactor && !Exists(checkpoint); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_TRUE(Exists(checkpoint)) << "no checkpoint of epoch 1";
  ::kill(pid, SIGTERM);
  const auto epoch_one = ReadFile(checkpoint);
  EXPECT_EQ(Wait(pid), 130) << "a stopped run exits 130";
  const auto log = ReadFile(dir + "/stderr.txt");
  ASSERT_TRUE(log.ok());
  EXPECT_NE(log->find("stopped during epoch 2, which is not saved; checkpoint of epoch 1"),
            std::string::npos)
      << *log;
  const auto kept = ReadFile(checkpoint);
  ASSERT_TRUE(epoch_one.ok() && kept.ok());
  EXPECT_TRUE(*kept == *epoch_one) << "the checkpoint of epoch 1 is kept as it was";
  auto stopped = models::ParseCheckpoint(*kept);
  ASSERT_TRUE(stopped.ok()) << stopped.status();
  EXPECT_EQ(stopped->state.epoch, 1);
  EXPECT_FALSE(Exists(dir + "/parts/model.pb"));

  ExpectResumeEndsAsTheWholeRun(config, dir, 2);
}

// A checkpoint cut short or with one byte changed is refused, named, and left as it is.
TEST(TrainCliTest, ResumeRefusesADamagedCheckpointAndLeavesIt) {
  const std::string dir = MakeTempDir("train_cli_");
  const std::string config = WriteConfig(dir, 200);
  const std::string checkpoint = dir + "/run/checkpoint.pb";
  ASSERT_EQ(RunToExit({kGlean, "train", "--config", config, "--out", dir + "/run",
                       "--stop_after_epoch", "100"}),
            130);
  const auto whole = ReadFile(checkpoint);
  ASSERT_TRUE(whole.ok());
  std::string flipped = *whole;
  flipped[flipped.size() / 2] ^= 0x10;  // inside the weights or Adam's moments
  const std::vector<std::string> damaged = {whole->substr(0, whole->size() - 3), flipped};
  for (const std::string& bytes : damaged) {
    ASSERT_TRUE(WriteFileAtomically(checkpoint, bytes).ok());
    EXPECT_EQ(Wait(Spawn({kGlean, "train", "--config", config, "--out", dir + "/run", "--resume"},
                         dir + "/stderr.txt")),
              1);
    const auto log = ReadFile(dir + "/stderr.txt");
    ASSERT_TRUE(log.ok());
    EXPECT_NE(log->find("glean: " + checkpoint + ": checkpoint: "), std::string::npos) << *log;
    const auto after = ReadFile(checkpoint);
    ASSERT_TRUE(after.ok());
    EXPECT_TRUE(*after == bytes) << "the damaged checkpoint is left as it was";
    EXPECT_FALSE(Exists(dir + "/run/model.pb"));
  }
}

TEST(TrainCliTest, ResumeRefusesAChangedConfig) {
  const std::string dir = MakeTempDir("train_cli_");
  ASSERT_EQ(RunToExit({kGlean, "train", "--config", WriteConfig(dir, 200), "--out", dir + "/run"}),
            0);
  EXPECT_EQ(RunToExit({kGlean, "train", "--config", WriteConfig(dir, 400), "--out", dir + "/run",
                       "--resume"}),
            1);
}

TEST(TrainCliTest, RemovesStaleTemporariesOfAKilledWrite) {
  const std::string dir = MakeTempDir("train_cli_");
  ASSERT_EQ(::mkdir((dir + "/run").c_str(), 0755), 0);
  // What a kill -9 during a checkpoint write leaves, and a file that is not ours.
  for (const char* name : {"/run/checkpoint.pb.tmp.Ab12Cd", "/run/checkpoint.pb.tmp.xY98zW",
                           "/run/notes.tmp.Ab12Cd"}) {
    ASSERT_TRUE(WriteFileAtomically(dir + name, "partial").ok());
  }
  ASSERT_EQ(RunToExit({kGlean, "train", "--config", WriteConfig(dir, 200), "--out", dir + "/run"}),
            0);
  EXPECT_FALSE(Exists(dir + "/run/checkpoint.pb.tmp.Ab12Cd"));
  EXPECT_FALSE(Exists(dir + "/run/checkpoint.pb.tmp.xY98zW"));
  EXPECT_TRUE(Exists(dir + "/run/notes.tmp.Ab12Cd"));
  EXPECT_TRUE(Exists(dir + "/run/model.pb"));
}

TEST(TrainCliTest, BadInputFailsCleanly) {
  const std::string dir = MakeTempDir("train_cli_");
  EXPECT_EQ(
      RunToExit({kGlean, "train", "--config", dir + "/missing.textproto", "--out", dir + "/x"}), 1);
  ASSERT_TRUE(WriteFileAtomically(dir + "/bad.pb", "not a model").ok());
  EXPECT_EQ(RunToExit({kGlean, "generate", "--model", dir + "/bad.pb"}), 1);
  EXPECT_EQ(RunToExit({kGlean, "generate", "--model", dir + "/bad.pb", "--mode", "sideways"}), 1);
  EXPECT_EQ(RunToExit({kGlean, "frobnicate"}), 2);
}

TEST(TrainCliTest, GeneratesFromATrainedModel) {
  const std::string dir = MakeTempDir("train_cli_");
  ASSERT_EQ(RunToExit({kGlean, "train", "--config", WriteConfig(dir, 200), "--out", dir + "/run"}),
            0);
  for (const char* mode : {"prior", "posterior", "target"}) {
    const std::string out = dir + "/" + mode + ".csv";
    ASSERT_EQ(RunToExit({kGlean, "generate", "--model", dir + "/run/model.pb", "--mode", mode,
                         "--samples", "7", "--sequence", "3", "--out", out}),
              0)
        << mode;
    auto csv = ReadFile(out);
    ASSERT_TRUE(csv.ok());
    const size_t lines = std::count(csv->begin(), csv->end(), '\n');
    EXPECT_EQ(lines, 31u) << mode << ": a header and 30 steps";
  }
  EXPECT_EQ(RunToExit({kGlean, "generate", "--model", dir + "/run/model.pb", "--mode", "target",
                       "--sequence", "60"}),
            1)
      << "the model has sequences 0..59";
}

const std::string kIntermediate =
    GLEAN_SOURCE_DIR "/model_repository/branching_intermediate/1/model.pb";
const std::string kTest0 =
    GLEAN_SOURCE_DIR "/data/branching_path/test/path_2g_test_0_softmax10.csv";

TEST(PlanCliTest, WritesAPlanThatReachesTheGoal) {
  const std::string dir = MakeTempDir("train_cli_");
  ASSERT_EQ(RunToExit({kGlean, "plan", "--model", kIntermediate, "--init", kTest0, "--goal", kTest0,
                       "--out", dir + "/plan.csv"}),
            0);
  auto plan = models::ParseCsv(*ReadFile(dir + "/plan.csv"));
  auto truth = models::ParseCsv(*ReadFile(kTest0));
  ASSERT_TRUE(plan.ok() && truth.ok());
  ASSERT_EQ(plan->rows.rows(), 30);
  EXPECT_EQ(plan->header, (std::vector<std::string>{"t", "x", "y"}));
  // Columns: t, x, y in both files.
  const double dx = plan->rows(29, 1) - truth->rows(29, 1),
               dy = plan->rows(29, 2) - truth->rows(29, 2);
  EXPECT_LT(dx * dx + dy * dy, 1e-3) << "the plan ends at the goal";
}

// `glean defaults` prints a model's plan defaults and writes a copy with one changed, weights,
// A and provenance as they were; a value beyond the plan limits writes nothing.
TEST(DefaultsCliTest, ChangesOnlyThePlanDefaults) {
  const std::string dir = MakeTempDir("defaults_cli_");
  const std::string out = dir + "/model.pb";
  EXPECT_EQ(RunToExit({kGlean, "defaults", kIntermediate}), 0);
  ASSERT_EQ(
      RunToExit({kGlean, "defaults", kIntermediate, "--step_iterations", "200", "--candidates",
                 "30", "--warm_candidates", "8", "--warm_iterations", "150", "--out", out}),
      0);
  absl::StatusOr<models::Model> before = models::ReadModelFile(kIntermediate);
  absl::StatusOr<models::Model> after = models::ReadModelFile(out);
  ASSERT_TRUE(before.ok() && after.ok());
  EXPECT_EQ(after->plan_defaults.step_iterations, 200);
  EXPECT_EQ(after->plan_defaults.candidates, 30);
  EXPECT_EQ(after->plan_defaults.warm_candidates, 8);
  EXPECT_EQ(after->plan_defaults.warm_iterations, 150);
  EXPECT_EQ(before->plan_defaults.warm_iterations, 0) << "a model carries no warm defaults unset";
  EXPECT_EQ(after->plan_defaults.iterations, before->plan_defaults.iterations);
  EXPECT_EQ(after->weights, before->weights);
  ASSERT_EQ(after->a.size(), before->a.size());
  for (size_t l = 0; l < before->a.size(); ++l) EXPECT_EQ(after->a[l], before->a[l]) << l;
  EXPECT_EQ(after->provenance.config_text, before->provenance.config_text);
  EXPECT_EQ(after->provenance.dataset_digest, before->provenance.dataset_digest);
  EXPECT_EQ(RunToExit({kGlean, "defaults", out, "--step_iterations", "0"}), 1);
  EXPECT_EQ(RunToExit({kGlean, "defaults", out, "--rate", "nan"}), 1);
  EXPECT_EQ(RunToExit({kGlean, "defaults", out, "--warm_iterations", "-1"}), 1);
  EXPECT_EQ(RunToExit({kGlean, "defaults", out, "--warm_candidates", "5000"}), 1);
  absl::StatusOr<models::Model> kept = models::ReadModelFile(out);
  ASSERT_TRUE(kept.ok());
  EXPECT_EQ(kept->plan_defaults.step_iterations, 200);
  EXPECT_EQ(kept->plan_defaults.rate, before->plan_defaults.rate);
  EXPECT_EQ(kept->plan_defaults.warm_iterations, 150);
}

TEST(PlanCliTest, RejectsBadInput) {
  const std::string dir = MakeTempDir("train_cli_");
  ASSERT_TRUE(WriteFileAtomically(dir + "/three.csv", "a,b,c\n0.1,0.2,0.3\n").ok());
  EXPECT_EQ(RunToExit({kGlean, "plan", "--model", kIntermediate, "--init", dir + "/three.csv",
                       "--goal", kTest0}),
            1);
  ASSERT_TRUE(WriteFileAtomically(dir + "/far.csv", "x,y\n0.1,7\n").ok());
  EXPECT_EQ(RunToExit({kGlean, "plan", "--model", kIntermediate, "--init", kTest0, "--goal",
                       dir + "/far.csv"}),
            1);
  EXPECT_EQ(RunToExit({kGlean, "plan", "--model", kIntermediate, "--init", kTest0, "--goal", kTest0,
                       "--iterations", "1000000"}),
            1);
  EXPECT_EQ(
      RunToExit({kGlean, "plan", "--model", dir + "/none.pb", "--init", kTest0, "--goal", kTest0}),
      1);
}

TEST(ExperimentCliTest, WritesTablesResultsAndPlots) {
  const std::string dir = MakeTempDir("train_cli_");
  ASSERT_TRUE(MakeDirectories(dir + "/tests").ok());
  for (const char* name : {"path_2g_test_1_softmax10.csv", "path_2g_test_12_softmax10.csv"}) {
    auto text = ReadFile(std::string(GLEAN_SOURCE_DIR "/data/branching_path/test/") + name);
    ASSERT_TRUE(text.ok());
    ASSERT_TRUE(WriteFileAtomically(dir + "/tests/" + name, *text).ok());
  }
  ASSERT_EQ(RunToExit({kGlean, "experiment", "branching", "--models", kIntermediate, "--test",
                       dir + "/tests", "--out", dir + "/out", "--runs", "2"}),
            0);
  auto md = ReadFile(dir + "/out/tables.md");
  ASSERT_TRUE(md.ok());
  for (const char* needle : {"Table unddist", "Table tgtdist", "Table plan1",
                             "| branching_intermediate |", "2 test sequences, 2 runs"}) {
    EXPECT_NE(md->find(needle), std::string::npos) << needle;
  }
  auto json = ReadFile(dir + "/out/results.json");
  ASSERT_TRUE(json.ok());
  EXPECT_NE(json->find("\"rmse\": ["), std::string::npos);
  EXPECT_NE(json->find("\"epochs\": 50000"), std::string::npos) << "model provenance is recorded";
  for (const char* svg : {"prior_generation.svg", "target_regeneration.svg", "plans_xy.svg",
                          "plans_x.svg", "target_kld.svg"}) {
    auto text = ReadFile(dir + "/out/" + svg);
    ASSERT_TRUE(text.ok()) << svg;
    EXPECT_EQ(text->rfind("<svg", 0), 0u) << svg;
    EXPECT_NE(text->find("</svg>"), std::string::npos) << svg;
  }
  EXPECT_EQ(RunToExit({kGlean, "experiment", "branching", "--models", kIntermediate, "--test",
                       dir + "/nowhere", "--out", dir + "/out2"}),
            1);
  // Warm-started plans of a stated size; a size no plan may have is refused by its field.
  ASSERT_EQ(RunToExit({kGlean, "experiment", "branching", "--models", kIntermediate, "--test",
                       dir + "/tests", "--out", dir + "/warm", "--runs", "1", "--warm_start",
                       "--candidates", "4", "--iterations", "30"}),
            0);
  auto warm = ReadFile(dir + "/warm/results.json");
  ASSERT_TRUE(warm.ok());
  EXPECT_NE(warm->find("\"rmse\": ["), std::string::npos);
  const std::string log = dir + "/bad.log";
  EXPECT_EQ(Wait(Spawn({kGlean, "experiment", "branching", "--models", kIntermediate, "--test",
                        dir + "/tests", "--out", dir + "/bad", "--candidates", "-3"},
                       log)),
            1);
  EXPECT_TRUE(absl::StrContains(ReadFile(log).value_or(""), "options.candidates = -3"));
}

}  // namespace
}  // namespace glean
