// ModelRepository in process, on a repository in a temporary directory: what each scan loads,
// reloads, drops and reports, that a broken file is reported once and never replaces what
// serves, that a held model outlives its unloading, and the words of every NOT_FOUND.
#include "server/model_repository.h"

#include <string>
#include <vector>

#include "base/atomic_file.h"
#include "gtest/gtest.h"
#include "models/io/model_file.h"
#include "tests/testing/status_testing.h"
#include "tests/testing/temp_dir.h"

namespace glean::server {
namespace {

using ::glean::testing::HasError;
using ::glean::testing::MakeTempDir;
using Strings = std::vector<std::string>;

const std::string kWeak = GLEAN_SOURCE_DIR "/model_repository/branching_weak/1/model.pb";
const std::string kStrong = GLEAN_SOURCE_DIR "/model_repository/branching_strong/1/model.pb";

class ModelRepositoryTest : public ::testing::Test {
 protected:
  void SetUp() override { root_ = MakeTempDir("model_repository_test_"); }

  std::string VersionPath(const std::string& name, int version) const {
    return root_ + "/" + name + "/" + std::to_string(version) + "/model.pb";
  }

  // Writes `bytes` as <name>/<version>/model.pb; the file's size or mtime changes with it.
  void Put(const std::string& name, int version, const std::string& bytes) {
    ASSERT_TRUE(MakeDirectories(root_ + "/" + name + "/" + std::to_string(version)).ok());
    ASSERT_TRUE(WriteFileAtomically(VersionPath(name, version), bytes).ok());
  }
  void PutModel(const std::string& name, int version, const std::string& from) {
    absl::StatusOr<std::string> bytes = ReadFile(from);
    ASSERT_TRUE(bytes.ok()) << bytes.status();
    Put(name, version, *bytes);
  }

  std::string root_;
};

TEST_F(ModelRepositoryTest, AScanLoadsEveryVersionAndServesTheHighestByDefault) {
  PutModel("branching", 1, kWeak);
  PutModel("branching", 3, kStrong);
  PutModel("other", 2, kWeak);
  // Not versions: a directory that is no number, and a version without its model file.
  Put("branching", 0, "");
  ASSERT_TRUE(MakeDirectories(root_ + "/branching/latest").ok());
  ASSERT_TRUE(MakeDirectories(root_ + "/branching/7").ok());
  ModelRepository repository(root_);
  const ScanReport report = repository.Scan();
  EXPECT_EQ(report.loaded, (Strings{"branching/1", "branching/3", "other/2"}));
  EXPECT_TRUE(report.removed.empty());
  EXPECT_EQ(repository.loaded_models(), 2);
  EXPECT_EQ(repository.List().at("branching"), (std::vector<int64_t>{1, 3}));

  absl::StatusOr<ServedModel> highest = repository.Get("branching", 0);
  ASSERT_TRUE(highest.ok()) << highest.status();
  EXPECT_EQ(highest->version, 3);
  EXPECT_EQ(highest->model->name, "branching");  // the directory's name, not the trained one's
  absl::StatusOr<ServedModel> first = repository.Get("branching", 1);
  ASSERT_TRUE(first.ok()) << first.status();
  EXPECT_NE(first->model->weights, highest->model->weights);

  // An unchanged repository loads nothing again.
  const ScanReport again = repository.Scan();
  EXPECT_TRUE(again.loaded.empty() && again.removed.empty() && again.failed.empty());
}

TEST_F(ModelRepositoryTest, AChangedFileIsReloadedAndAGoneOneDroppedWhileHeldCopiesLive) {
  PutModel("branching", 1, kWeak);
  PutModel("branching", 2, kWeak);
  ModelRepository repository(root_);
  repository.Scan();
  absl::StatusOr<ServedModel> held = repository.Get("branching", 1);
  ASSERT_TRUE(held.ok()) << held.status();
  const std::vector<float> weak_weights = held->model->weights;

  PutModel("branching", 1, kStrong);
  ASSERT_EQ(::remove(VersionPath("branching", 2).c_str()), 0);
  const ScanReport report = repository.Scan();
  EXPECT_EQ(report.loaded, (Strings{"branching/1"}));
  EXPECT_EQ(report.removed, (Strings{"branching/2"}));
  absl::StatusOr<ServedModel> reloaded = repository.Get("branching", 0);
  ASSERT_TRUE(reloaded.ok()) << reloaded.status();
  EXPECT_EQ(reloaded->version, 1);
  EXPECT_NE(reloaded->model->weights, weak_weights);
  // A plan that held the old model still reads its weights.
  EXPECT_EQ(held->model->weights, weak_weights);
  EXPECT_TRUE(HasError(repository.Get("branching", 2).status(), absl::StatusCode::kNotFound,
                       {"version: model 'branching' has no version 2"}));
}

TEST_F(ModelRepositoryTest, ABrokenFileIsReportedOnceAndTheLoadedVersionKeepsServing) {
  PutModel("branching", 1, kWeak);
  ModelRepository repository(root_);
  repository.Scan();
  absl::StatusOr<ServedModel> before = repository.Get("branching", 1);
  ASSERT_TRUE(before.ok()) << before.status();

  Put("branching", 1, "not a model");
  Put("branching", 2, "cut short");
  const ScanReport report = repository.Scan();
  ASSERT_EQ(report.failed.size(), 2u);
  EXPECT_NE(report.failed[0].find("branching/1: "), std::string::npos) << report.failed[0];
  EXPECT_NE(report.failed[1].find("branching/2: "), std::string::npos) << report.failed[1];
  EXPECT_TRUE(report.loaded.empty());
  absl::StatusOr<ServedModel> serving = repository.Get("branching", 0);
  ASSERT_TRUE(serving.ok()) << serving.status();
  EXPECT_EQ(serving->version, 1);
  EXPECT_EQ(serving->model, before->model);

  // Unchanged broken files are not reported again; repaired, the version loads.
  EXPECT_TRUE(repository.Scan().failed.empty());
  PutModel("branching", 2, kStrong);
  EXPECT_EQ(repository.Scan().loaded, (Strings{"branching/2"}));
}

TEST_F(ModelRepositoryTest, AnUnloadedModelStaysOutOfScansUntilLoadedAgain) {
  PutModel("branching", 1, kWeak);
  ModelRepository repository(root_);
  repository.Scan();
  ASSERT_TRUE(repository.Unload("branching").ok());
  EXPECT_TRUE(HasError(repository.Get("branching", 0).status(), absl::StatusCode::kNotFound,
                       {"model: no model named 'branching'"}));
  EXPECT_TRUE(repository.Scan().loaded.empty());
  EXPECT_EQ(repository.loaded_models(), 0);
  EXPECT_TRUE(HasError(repository.Unload("branching"), absl::StatusCode::kNotFound,
                       {"name: model 'branching' is not loaded"}));

  ScanReport report;
  absl::StatusOr<std::vector<int64_t>> versions = repository.Load("branching", &report);
  ASSERT_TRUE(versions.ok()) << versions.status();
  EXPECT_EQ(*versions, (std::vector<int64_t>{1}));
  EXPECT_EQ(report.loaded, (Strings{"branching/1"}));
  EXPECT_TRUE(repository.Get("branching", 1).ok());
}

TEST_F(ModelRepositoryTest, LoadRefusesNamesOutsideTheRepositoryAndModelsWithNothingToLoad) {
  ModelRepository repository(root_);
  for (const std::string name : {"", "..", ".", "a/b", "missing"}) {
    ScanReport report;
    EXPECT_TRUE(HasError(repository.Load(name, &report).status(), absl::StatusCode::kNotFound,
                         {"name: no model directory", root_}))
        << name;
  }
  Put("broken", 1, "garbage");
  ScanReport report;
  EXPECT_TRUE(HasError(repository.Load("broken", &report).status(), absl::StatusCode::kNotFound,
                       {"name: model 'broken' has no loadable version (broken/1: "}));
}

}  // namespace
}  // namespace glean::server
