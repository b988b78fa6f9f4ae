// The shipped models and the 2D test sequences, for the tests that plan with them.
#ifndef GLEAN_TESTS_TESTING_SHIPPED_MODELS_H_
#define GLEAN_TESTS_TESTING_SHIPPED_MODELS_H_

#include <string>
#include <utility>

#include "gtest/gtest.h"
#include "models/dataset.h"
#include "models/io/model_file.h"
#include "models/model.h"

namespace glean::testing {

// The 2D task's intermediate network, the one most daemon tests serve.
inline constexpr char kBranchingIntermediatePath[] =
    GLEAN_SOURCE_DIR "/model_repository/branching_intermediate/1/model.pb";

// model_repository/<name>/1/model.pb; a failed read fails the test.
inline models::Model ShippedModel(const std::string& name) {
  auto m = models::ReadModelFile(std::string(GLEAN_SOURCE_DIR "/model_repository/") + name +
                                 "/1/model.pb");
  EXPECT_TRUE(m.ok()) << m.status();
  return *std::move(m);
}

// 2D test sequence `index` of data/branching_path/test, raw [T, 2].
inline models::Trajectory BranchingTestSequence(const models::Model& model, int index) {
  auto data =
      models::LoadDataset(std::string(GLEAN_SOURCE_DIR "/data/branching_path/test/path_2g_test_") +
                              std::to_string(index) + "_softmax10.csv",
                          model.spec.codec, model.spec.timesteps);
  EXPECT_TRUE(data.ok()) << data.status();
  return data->raw[0];
}

}  // namespace glean::testing

#endif  // GLEAN_TESTS_TESTING_SHIPPED_MODELS_H_
