#include "models/io/model_file.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "absl/base/config.h"
#include "glean/v1/model.pb.h"
#include "gtest/gtest.h"
#include "models/autoregressive_test_data.h"
#include "models/autoregressive_trainer.h"
#include "models/input_limits.h"
#include "models/pvrnn_trainer.h"
#include "models/reference_specs.h"
#include "tests/testing/temp_dir.h"

namespace glean::models {
namespace {

Model SmallModel() {
  Model m;
  m.name = "branching_test";
  m.spec = Branching2dSpec(0.01, 0.005, 0.01);
  m.sequences = 4;
  TrainOptions options;
  options.seed = 9;
  TrainingState s = InitialState(m.spec, m.sequences, options);
  m.weights.assign(s.weights.data(), s.weights.data() + s.weights.size());
  for (MatR<float>& a : s.a) a.setRandom();
  m.a = s.a;
  m.provenance.epochs = 12;
  m.provenance.dataset_digest = "fnv1a64:0123456789abcdef";
  m.provenance.final_kld = {0.1, 0.2};
  return m;
}

template <typename T>
void ExpectDataLoss(const absl::StatusOr<T>& m, const std::string& needle) {
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), absl::StatusCode::kDataLoss) << m.status();
  EXPECT_NE(m.status().message().find(needle), std::string::npos) << m.status();
}

TEST(ModelFileTest, RoundTripsEverything) {
  const Model m = SmallModel();
  auto back = ParseModel(SerializeModel(m));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->name, m.name);
  EXPECT_EQ(back->weights, m.weights);
  ASSERT_EQ(back->a.size(), m.a.size());
  for (size_t l = 0; l < m.a.size(); ++l) EXPECT_EQ(back->a[l], m.a[l]);
  EXPECT_EQ(back->spec.layers[1].neurons, 10);
  EXPECT_EQ(back->spec.codec.dim(1).name, "y");
  EXPECT_EQ(back->provenance.dataset_digest, m.provenance.dataset_digest);
  EXPECT_EQ(back->provenance.final_kld, m.provenance.final_kld);
  EXPECT_EQ(back->sequences, 4);
}

TEST(ModelFileTest, RejectsTruncatedFiles) {
  const std::string bytes = SerializeModel(SmallModel());
  ExpectDataLoss(ParseModel(""), "empty");
  // Every cut either fails to parse or loses tensors or values: never a crash or a silent model.
  for (size_t cut : {bytes.size() / 7, bytes.size() / 2, bytes.size() - 3}) {
    auto m = ParseModel(bytes.substr(0, cut));
    EXPECT_FALSE(m.ok()) << "cut at " << cut;
    EXPECT_EQ(m.status().code(), absl::StatusCode::kDataLoss);
  }
}

TEST(ModelFileTest, RejectsForeignFiles) {
  ExpectDataLoss(ParseModel("this is a text file, not a model\n"), "");
  glean::v1::Model other;
  other.set_format("tensorflow.checkpoint");
  ExpectDataLoss(ParseModel(other.SerializeAsString()), "format");
}

TEST(ModelFileTest, RejectsInconsistentFiles) {
  glean::v1::Model p;
  ASSERT_TRUE(p.ParseFromString(SerializeModel(SmallModel())));
  p.clear_content_sha256();  // edited below, as files were before digests

  glean::v1::Model wrong_shape = p;
  wrong_shape.mutable_weights(0)->set_shape(0, 3);
  ExpectDataLoss(ParseModel(wrong_shape.SerializeAsString()), "'Wz1' has shape");

  glean::v1::Model missing_values = p;
  missing_values.mutable_weights(2)->mutable_values()->RemoveLast();
  ExpectDataLoss(ParseModel(missing_values.SerializeAsString()), "'Wcl1' has 399 values");

  glean::v1::Model nan = p;
  nan.mutable_weights(4)->set_values(7, std::nanf(""));
  ExpectDataLoss(ParseModel(nan.SerializeAsString()), "'Whl1' value 7 is nan");

  glean::v1::Model renamed = p;
  renamed.mutable_weights(1)->set_name("bias");
  ExpectDataLoss(ParseModel(renamed.SerializeAsString()), "'bias' where 'bz1' belongs");

  glean::v1::Model fewer = p;
  fewer.mutable_weights()->RemoveLast();
  ExpectDataLoss(ParseModel(fewer.SerializeAsString()), "23 weight tensors");

  glean::v1::Model a_shape = p;
  a_shape.mutable_provenance()->set_sequences(5);
  ExpectDataLoss(ParseModel(a_shape.SerializeAsString()), "'A1' has shape");

  glean::v1::Model no_layers = p;
  no_layers.mutable_architecture()->clear_layers();
  ExpectDataLoss(ParseModel(no_layers.SerializeAsString()), "layers is empty");
}

Model SmallAutoregressiveModel(ModelKind kind) {
  Model m;
  m.name = std::string("small_") + ModelKindName(kind);
  m.kind = kind;
  m.spec = SmallAutoregressiveSpec(kind);
  m.sequences = 5;
  TrainOptions options;
  options.seed = 2;
  TrainingState s = AutoregressiveInitialState(kind, m.spec, m.sequences, options);
  m.weights.assign(s.weights.data(), s.weights.data() + s.weights.size());
  for (MatR<float>& a : s.a) a.setRandom();
  m.a = s.a;
  m.provenance.final_kld = {0.1, 0.2, 0.3};
  return m;
}

TEST(ModelFileTest, RoundTripsFmAndSiModels) {
  for (ModelKind kind : {ModelKind::kFm, ModelKind::kSi}) {
    const Model m = SmallAutoregressiveModel(kind);
    auto back = ParseModel(SerializeModel(m));
    ASSERT_TRUE(back.ok()) << back.status();
    EXPECT_EQ(back->kind, m.kind);
    EXPECT_EQ(back->weights, m.weights);
    EXPECT_EQ(back->sequences, 5);
    EXPECT_EQ(back->spec.goal_dims, m.spec.goal_dims);
    EXPECT_EQ(back->spec.layers[0].z_units, kind == ModelKind::kSi ? 12 : 0);
    ASSERT_EQ(back->a.size(), kind == ModelKind::kSi ? 3u : 0u);
    for (size_t l = 0; l < m.a.size(); ++l) EXPECT_EQ(back->a[l], m.a[l]);
    EXPECT_EQ(SerializeModel(*back), SerializeModel(m));
  }
  glean::v1::Model p;
  ASSERT_TRUE(p.ParseFromString(SerializeModel(SmallAutoregressiveModel(ModelKind::kSi))));
  p.clear_content_sha256();  // edited below, as files were before digests
  EXPECT_EQ(p.weights(0).name(), "Win");
  EXPECT_EQ(p.weights(2).name(), "Wz1");
  EXPECT_EQ(p.adaptation(0).shape(0), 1);  // the initial latent only
  EXPECT_EQ(p.adaptation(0).shape(2), 24);
}

TEST(ModelFileTest, RejectsInconsistentFmAndSiFiles) {
  glean::v1::Model si;
  ASSERT_TRUE(si.ParseFromString(SerializeModel(SmallAutoregressiveModel(ModelKind::kSi))));
  si.clear_content_sha256();  // edited below, as files were before digests
  glean::v1::Model fm;
  ASSERT_TRUE(fm.ParseFromString(SerializeModel(SmallAutoregressiveModel(ModelKind::kFm))));
  fm.clear_content_sha256();  // edited below, as files were before digests

  glean::v1::Model unknown = fm;
  unknown.set_kind("lstm");
  ExpectDataLoss(ParseModel(unknown.SerializeAsString()), "kind 'lstm'");

  // The same weights read as another kind do not fit.
  glean::v1::Model as_si = fm;
  as_si.set_kind("si");
  ExpectDataLoss(ParseModel(as_si.SerializeAsString()), "z_units = 0");
  glean::v1::Model as_glean = si;
  as_glean.set_kind("glean");
  ExpectDataLoss(ParseModel(as_glean.SerializeAsString()), "weight tensors");

  glean::v1::Model fm_with_a = fm;
  *fm_with_a.add_adaptation() = si.adaptation(0);
  ExpectDataLoss(ParseModel(fm_with_a.SerializeAsString()), "an fm model none");

  glean::v1::Model si_a_over_time = si;
  si_a_over_time.mutable_adaptation(1)->set_shape(0, 12);
  ExpectDataLoss(ParseModel(si_a_over_time.SerializeAsString()), "'A2' has shape");

  glean::v1::Model fm_no_goal = fm;
  fm_no_goal.mutable_architecture()->clear_goal_dims();
  ExpectDataLoss(ParseModel(fm_no_goal.SerializeAsString()), "goal_dims");
}

TEST(CheckpointTest, RoundTripsAnSiCheckpoint) {
  const Model m = SmallAutoregressiveModel(ModelKind::kSi);
  TrainOptions options;
  TrainingState s = AutoregressiveInitialState(ModelKind::kSi, m.spec, m.sequences, options);
  s.weights = Eigen::Map<const VecX<float>>(m.weights.data(), m.weights.size());
  s.a = m.a;
  s.epoch = 3;
  VecX<float> g = VecX<float>::Ones(s.a_adam.size());
  VecX<float> a_flat = VecX<float>::Zero(s.a_adam.size());
  s.a_adam.Step(a_flat.data(), g.data());
  auto back = ParseCheckpoint(SerializeCheckpoint(m, s));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->model.kind, ModelKind::kSi);
  EXPECT_EQ(back->state.epoch, 3);
  EXPECT_EQ(back->state.a_adam.step(), 1);
  EXPECT_EQ(back->state.a_adam.m(), s.a_adam.m());
  ASSERT_EQ(back->state.a.size(), 3u);
  EXPECT_EQ(back->state.a[2], m.a[2]);
}

TEST(CheckpointTest, RoundTripsTheOptimiserState) {
  const Model m = SmallModel();
  TrainOptions options;
  TrainingState s = InitialState(m.spec, m.sequences, options);
  s.weights = Eigen::Map<const VecX<float>>(m.weights.data(), m.weights.size());
  s.a = m.a;
  s.epoch = 12;
  VecX<float> g = VecX<float>::Ones(s.weights.size());
  s.weights_adam.Step(s.weights.data(), g.data());
  auto back = ParseCheckpoint(SerializeCheckpoint(m, s));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->state.epoch, 12);
  EXPECT_EQ(back->state.weights_adam.step(), 1);
  EXPECT_EQ(back->state.weights_adam.m(), s.weights_adam.m());
  EXPECT_EQ(back->state.weights_adam.v(), s.weights_adam.v());
  EXPECT_EQ(ParseCheckpoint("garbage").status().code(), absl::StatusCode::kDataLoss);
}

std::string SmallCheckpoint() {
  const Model m = SmallModel();
  TrainOptions options;
  TrainingState s = InitialState(m.spec, m.sequences, options);
  s.weights = Eigen::Map<const VecX<float>>(m.weights.data(), m.weights.size());
  s.a = m.a;
  return SerializeCheckpoint(m, s);
}

TEST(CheckpointTest, RefusesACheckpointCutShortOrAltered) {
  const std::string bytes = SmallCheckpoint();
  ASSERT_TRUE(ParseCheckpoint(bytes).ok());
  for (size_t cut : {1, 3, 40, 1000}) {
    EXPECT_EQ(ParseCheckpoint(bytes.substr(0, bytes.size() - cut)).status().code(),
              absl::StatusCode::kDataLoss)
        << "cut by " << cut << " bytes";
  }
  // One bit of one weight flipped: the file still parses.
  glean::v1::Checkpoint p;
  ASSERT_TRUE(p.ParseFromString(bytes));
  const float w = p.model().weights(2).values(3);
  const std::string pattern(reinterpret_cast<const char*>(&w), sizeof(w));
  std::string flipped = bytes;
  const size_t at = flipped.find(pattern);
  ASSERT_NE(at, std::string::npos);
  flipped[at] ^= 1;
  ExpectDataLoss(ParseCheckpoint(flipped), "content digest");
}

TEST(CheckpointTest, ACheckpointWithoutADigestLoadsOnlyWithEveryField) {
  glean::v1::Checkpoint p;
  ASSERT_TRUE(p.ParseFromString(SmallCheckpoint()));
  p.clear_content_sha256();
  ASSERT_TRUE(ParseCheckpoint(p.SerializeAsString()).ok()) << "a complete checkpoint";
  glean::v1::Checkpoint no_a_adam = p;
  no_a_adam.clear_adaptation_adam();
  ExpectDataLoss(ParseCheckpoint(no_a_adam.SerializeAsString()), "adaptation_adam is missing");
  glean::v1::Checkpoint no_weights_adam = p;
  no_weights_adam.clear_weights_adam();
  ExpectDataLoss(ParseCheckpoint(no_weights_adam.SerializeAsString()), "weights_adam is missing");
}

}  // namespace
// 16 layers of 4096 units and 140 dims of 1000 bins: every size within its own bound, but the
// weights would number over 2^31, which no int (and no memory here) holds.
glean::v1::Model HugeArchitectureModel() {
  glean::v1::Model p;
  p.set_format("glean.model.v1");
  p.set_kind("glean");
  p.mutable_provenance()->set_sequences(1);
  p.mutable_plan_defaults()->set_iterations(500);
  auto* arch = p.mutable_architecture();
  for (int l = 0; l < 16; ++l) {
    auto* layer = arch->add_layers();
    layer->set_neurons(4096);
    layer->set_z_units(4096);
    layer->set_tau(2);
  }
  arch->set_timesteps(30);
  for (int d = 0; d < 140; ++d) {
    auto* dim = arch->add_dims();
    dim->set_name("d");
    dim->set_min(0);
    dim->set_max(1);
    dim->set_sigma(0.01);
    dim->set_bins(1000);
  }
  return p;
}

TEST(ModelFileTest, RejectsAnArchitectureWithTooManyParametersNamingTheCount) {
  auto m = ParseModel(HugeArchitectureModel().SerializeAsString());
  ExpectDataLoss(m, "parameters");
  EXPECT_NE(m.status().message().find(std::to_string(kMaxParameters)), std::string::npos)
      << m.status();
}

TEST(ModelFileTest, RejectsTooManyDimsNamingTheCount) {
  glean::v1::Model p;
  ASSERT_TRUE(p.ParseFromString(SerializeModel(SmallModel())));
  p.clear_content_sha256();  // edited below, as files were before digests
  auto* arch = p.mutable_architecture();
  while (arch->dims_size() < 1025) *arch->add_dims() = arch->dims(0);
  ExpectDataLoss(ParseModel(p.SerializeAsString()), "1025 dims");
}

// AddressSanitizer reserves terabytes of shadow memory, so an address-space limit cannot be set
// under it.
#if !defined(ABSL_HAVE_ADDRESS_SANITIZER)
// Parses `bytes` with 128 MB more address space than is mapped now and exits 0 if the parse
// fails with DATA_LOSS (an allocation past the limit aborts instead).
void ParseUnderAnAddressSpaceLimit(const std::string& bytes) {
  long pages = 0;
  if (FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%ld", &pages) != 1) pages = 0;
    std::fclose(f);
  }
  const rlim_t limit = static_cast<rlim_t>(pages) * ::sysconf(_SC_PAGESIZE) + (128 << 20);
  const rlimit rl{limit, limit};
  ::setrlimit(RLIMIT_AS, &rl);
  auto m = ParseModel(bytes);
  std::_Exit(!m.ok() && m.status().code() == absl::StatusCode::kDataLoss ? 0 : 1);
}

TEST(ModelFileDeathTest, ChecksEveryTensorBeforeAllocatingTheWeights) {
  // One layer of 4096 neurons and 2048 z units: 42 million weights (168 MB, inside the limit on
  // weights) declared by a file of a few kilobytes whose tensors hold no values.
  NetworkSpec spec;
  spec.layers = {{4096, 2048, 2.0, 0.01}};
  spec.timesteps = 30;
  spec.codec = Codec({{"x", "", 0, 1, 0.005, 10}, {"y", "", 0, 1, 0.005, 10}});
  glean::v1::Model p;
  ASSERT_TRUE(p.ParseFromString(SerializeModel(SmallModel())));
  p.clear_content_sha256();  // edited below, as files were before digests
  p.clear_weights();
  p.mutable_architecture()->clear_layers();
  auto* layer = p.mutable_architecture()->add_layers();
  layer->set_neurons(4096);
  layer->set_z_units(2048);
  layer->set_tau(2);
  ASSERT_GT(spec.ParameterCount(ModelKind::kGlean) * 4, int64_t{128} << 20);
  ASSERT_LE(spec.ParameterCount(ModelKind::kGlean), kMaxParameters);
  const ParamLayout layout(spec);
  for (const TensorSlot& s : layout.slots()) p.add_weights()->set_name(s.name);
  const std::string bytes = p.SerializeAsString();
  ASSERT_LT(bytes.size(), 4000u);
  EXPECT_EXIT(ParseUnderAnAddressSpaceLimit(bytes), ::testing::ExitedWithCode(0), "");
}
#endif

TEST(ModelFileTest, RefusesAFileOverTheSizeLimitBeforeReadingIt) {
  const std::string path = ::glean::testing::MakeTempDir("model_file_test_") + "/huge_model.pb";
  const int fd = ::open(path.c_str(), O_CREAT | O_TRUNC | O_WRONLY, 0644);
  ASSERT_GE(fd, 0);
  // A sparse file of 2 GiB: no disk, and nothing read if the size is checked first.
  ASSERT_EQ(::ftruncate(fd, kMaxModelFileBytes + 1), 0);
  ::close(fd);
  auto m = ReadModelFile(path);
  ::unlink(path.c_str());
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), absl::StatusCode::kFailedPrecondition) << m.status();
  EXPECT_NE(m.status().message().find("2147483648 bytes"), std::string::npos) << m.status();
  EXPECT_NE(m.status().message().find(path), std::string::npos) << m.status();
}

TEST(ModelFileTest, RejectsHugeWeightsAndPlanDefaultsBeyondThePlanLimits) {
  glean::v1::Model p;
  ASSERT_TRUE(p.ParseFromString(SerializeModel(SmallModel())));
  p.clear_content_sha256();  // edited below, as files were before digests
  glean::v1::Model huge = p;
  huge.mutable_weights(2)->set_values(1, 3.4e38f);
  ExpectDataLoss(ParseModel(huge.SerializeAsString()), "'Wcl1' value 1 is 3.4e+38");
  glean::v1::Model negative = p;
  negative.mutable_adaptation(0)->set_values(0, -2e6f);
  ExpectDataLoss(ParseModel(negative.SerializeAsString()), "|value| <= 1e+06");
  glean::v1::Model candidates = p;
  candidates.mutable_plan_defaults()->set_candidates(100000);
  ExpectDataLoss(ParseModel(candidates.SerializeAsString()), "plan_defaults.candidates = 100000");
  glean::v1::Model iterations = p;
  iterations.mutable_plan_defaults()->set_iterations(2000000000);
  ExpectDataLoss(ParseModel(iterations.SerializeAsString()),
                 "plan_defaults.iterations = 2000000000");
  glean::v1::Model step = p;
  step.mutable_plan_defaults()->set_step_iterations(30000);
  ExpectDataLoss(ParseModel(step.SerializeAsString()),
                 "plan_defaults.step_iterations = 30000; need 1..20000");
  glean::v1::Model unset = p;
  unset.mutable_plan_defaults()->clear_step_iterations();  // as files were before the field
  absl::StatusOr<Model> old = ParseModel(unset.SerializeAsString());
  ASSERT_TRUE(old.ok()) << old.status();
  EXPECT_EQ(old->plan_defaults.step_iterations, 20);
}

// Every model that ships loads, its weights and A well inside kMaxAbsWeight.
TEST(ModelFileTest, EveryShippedModelLoadsWithinTheWeightBound) {
  const std::string root = GLEAN_SOURCE_DIR "/model_repository";
  DIR* d = ::opendir(root.c_str());
  ASSERT_NE(d, nullptr) << root;
  int models = 0;
  float largest = 0;
  while (const dirent* e = ::readdir(d)) {
    if (e->d_name[0] == '.') continue;
    const std::string path = root + "/" + e->d_name + "/1/model.pb";
    auto m = ReadModelFile(path);
    ASSERT_TRUE(m.ok()) << m.status();
    ++models;
    for (float w : m->weights) largest = std::max(largest, std::abs(w));
    for (const MatR<float>& a : m->a) largest = std::max(largest, a.cwiseAbs().maxCoeff());
  }
  ::closedir(d);
  EXPECT_GE(models, 19);
  EXPECT_LT(largest, 100) << "the largest |value| of a shipped model";
  std::printf("%d shipped models; the largest |weight or A| is %g\n", models, largest);
}

TEST(ModelFileTest, RefusesAFileWhoseContentDoesNotMatchItsDigest) {
  std::string bytes = SerializeModel(SmallModel());
  // One bit of one weight flipped: the file still parses and every value is finite.
  glean::v1::Model p;
  ASSERT_TRUE(p.ParseFromString(SerializeModel(SmallModel())));
  const float w = p.weights(2).values(3);
  const std::string pattern(reinterpret_cast<const char*>(&w), sizeof(w));
  const size_t at = bytes.find(pattern);
  ASSERT_NE(at, std::string::npos);
  bytes[at] ^= 1;
  ExpectDataLoss(ParseModel(bytes), "content digest");
}

TEST(ModelFileTest, AFileWithoutADigestLoadsOnlyWithEveryRequiredField) {
  glean::v1::Model p;
  ASSERT_TRUE(p.ParseFromString(SerializeModel(SmallModel())));
  p.clear_content_sha256();
  ASSERT_TRUE(ParseModel(p.SerializeAsString()).ok()) << "a complete file without a digest";
  // Cut exactly before its last field, plan_defaults: it parses, but a field is missing.
  glean::v1::Model cut = p;
  cut.clear_plan_defaults();
  const std::string whole = p.SerializeAsString(), cut_bytes = cut.SerializeAsString();
  ASSERT_EQ(whole.substr(0, cut_bytes.size()), cut_bytes) << "the cut file is a prefix";
  ExpectDataLoss(ParseModel(cut_bytes), "plan_defaults is missing");
  glean::v1::Model no_provenance = p;
  no_provenance.clear_provenance();
  ExpectDataLoss(ParseModel(no_provenance.SerializeAsString()), "provenance is missing");
}

TEST(ModelFileTest, RejectsAnAbsurdBinCountNamingIt) {
  glean::v1::Model p;
  ASSERT_TRUE(p.ParseFromString(SerializeModel(SmallModel())));
  p.clear_content_sha256();  // edited below, as files were before digests
  p.mutable_architecture()->mutable_dims(0)->set_bins(2147483647);
  ExpectDataLoss(ParseModel(p.SerializeAsString()), "bins = 2147483647");
}

}  // namespace glean::models
