// One-step look-ahead prediction (models/look_ahead.h): GLean on the shipped 2D model, FM and SI
// on small models trained on the synthetic sensory-motor task.
#include "models/look_ahead.h"

#include <cmath>
#include <limits>
#include <string>

#include "gtest/gtest.h"
#include "models/autoregressive_test_data.h"
#include "models/dataset.h"
#include "models/generator.h"
#include "models/io/model_file.h"

namespace glean::models {
namespace {

const Model& BranchingModel() {
  static const Model* m = [] {
    auto model =
        ReadModelFile(GLEAN_SOURCE_DIR "/model_repository/branching_intermediate/1/model.pb");
    EXPECT_TRUE(model.ok()) << model.status();
    return new Model(*model);
  }();
  return *m;
}

Trajectory BranchingTest(int index) {
  auto data = LoadDataset(std::string(GLEAN_SOURCE_DIR "/data/branching_path/test/path_2g_test_") +
                              std::to_string(index) + "_softmax10.csv",
                          BranchingModel().spec.codec, BranchingModel().spec.timesteps);
  EXPECT_TRUE(data.ok()) << data.status();
  return data->raw[0];
}

Model SmallTrained(ModelKind kind) {
  absl::StatusOr<Model> m = SmallTrainedModel(kind, 8);
  EXPECT_TRUE(m.ok()) << m.status();
  return *std::move(m);
}

double Rmse(const Trajectory& a, const Trajectory& b) {
  return std::sqrt((a - b).bottomRows(a.rows() - 1).array().square().mean());
}

LookAheadOptions Quick() {
  LookAheadOptions o;
  o.iterations = 30;
  o.seed = 5;
  return o;
}

TEST(LookAheadTest, GleanErrorRegressionPredictsBetterThanThePrior) {
  const Model& m = BranchingModel();
  const Trajectory truth = BranchingTest(3);
  auto predicted = PredictOneStepAhead(m, truth, Quick());
  ASSERT_TRUE(predicted.ok()) << predicted.status();
  ASSERT_EQ(predicted->rows(), truth.rows());
  // The baseline: the network's own expectation with no evidence, prior means at every step.
  const int T = m.spec.timesteps;
  std::vector<MatR<double>> a, eps;
  for (const LayerSpec& l : m.spec.layers) {
    a.push_back(MatR<double>::Zero(T, 2 * l.z_units));
    eps.push_back(MatR<double>::Zero(T, l.z_units));
  }
  const Trajectory prior = GenerateWithNoise(m.spec, m.weights, a, eps, eps, 0).trajectories[0];
  const double regressed = Rmse(*predicted, truth), unconditioned = Rmse(prior, truth);
  EXPECT_LT(regressed, 0.03);
  EXPECT_LT(regressed, 0.5 * unconditioned) << regressed << " vs " << unconditioned;
}

// A prediction of frame k may read frames 0..k-1 only: changing the frames after k0 must leave
// the predictions of frames up to k0 + 1 bit for bit as they were.
class LookAheadCausalityTest : public ::testing::TestWithParam<ModelKind> {};

TEST_P(LookAheadCausalityTest, PredictionsReadOnlyThePast) {
  const ModelKind kind = GetParam();
  const Model m = kind == ModelKind::kGlean ? BranchingModel() : SmallTrained(kind);
  const Trajectory truth =
      kind == ModelKind::kGlean ? BranchingTest(12) : SmallAutoregressiveData(m.spec, 15)[5];
  const int k0 = truth.rows() / 2;
  Trajectory changed = truth;
  for (int k = k0 + 1; k < truth.rows(); ++k) {
    for (int j = 0; j < truth.cols(); ++j) {
      const DimCodec& d = m.spec.codec.dim(j);
      changed(k, j) = d.min + 0.9 * (d.max - d.min) - 0.8 * (truth(k, j) - d.min);
    }
  }
  auto a = PredictOneStepAhead(m, truth, Quick());
  auto b = PredictOneStepAhead(m, changed, Quick());
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_TRUE(a->topRows(k0 + 2) == b->topRows(k0 + 2));
  EXPECT_FALSE(a->bottomRows(truth.rows() - k0 - 2) == b->bottomRows(truth.rows() - k0 - 2));
  // Seeded: the same request gives the same predictions.
  auto again = PredictOneStepAhead(m, truth, Quick());
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(*a == *again);
}

INSTANTIATE_TEST_SUITE_P(Kinds, LookAheadCausalityTest,
                         ::testing::Values(ModelKind::kGlean, ModelKind::kFm, ModelKind::kSi),
                         [](const auto& info) { return std::string(ModelKindName(info.param)); });

TEST(LookAheadTest, TrainedBaselinesPredictTheNextFrame) {
  for (ModelKind kind : {ModelKind::kFm, ModelKind::kSi}) {
    const Model m = SmallTrained(kind);
    const Trajectory truth = SmallAutoregressiveData(m.spec, 15)[6];  // between trained sequences
    auto predicted = PredictOneStepAhead(m, truth, Quick());
    ASSERT_TRUE(predicted.ok()) << predicted.status();
    // Holding the last frame is the naive one-step predictor; the models must beat it.
    Trajectory hold = truth;
    for (int k = 1; k < truth.rows(); ++k) hold.row(k) = truth.row(k - 1);
    EXPECT_LT(Rmse(*predicted, truth), Rmse(hold, truth)) << ModelKindName(kind);
  }
}

TEST(LookAheadTest, RejectsBadInputNamingTheField) {
  const Model& m = BranchingModel();
  const Trajectory truth = BranchingTest(0);
  auto wrong = PredictOneStepAhead(m, truth.topRows(10), Quick());
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.status().message().find("truth has shape [10, 2]"), std::string::npos)
      << wrong.status();
  Trajectory nan = truth;
  nan(4, 1) = std::numeric_limits<double>::quiet_NaN();
  auto bad = PredictOneStepAhead(m, nan, Quick());
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("truth"), std::string::npos) << bad.status();
  LookAheadOptions o = Quick();
  o.iterations = 0;
  EXPECT_NE(PredictOneStepAhead(m, truth, o).status().message().find("iterations = 0"),
            std::string::npos);
  o = Quick();
  o.closed_loop_ratio = 1.5;
  EXPECT_NE(PredictOneStepAhead(m, truth, o).status().message().find("closed_loop_ratio = 1.5"),
            std::string::npos);
}

}  // namespace
}  // namespace glean::models
