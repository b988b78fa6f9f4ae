#include "models/io/model_file.h"

#include <openssl/sha.h>

#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "base/atomic_file.h"
#include "base/status_macros.h"
#include "glean/v1/model.pb.h"
#include "models/autoregressive_kernel.h"
#include "models/input_limits.h"
#include "models/io/architecture_proto.h"
#include "models/plan.h"
#include "models/training.h"

namespace glean::models {
namespace {

constexpr char kFormat[] = "glean.model.v1";

absl::Status Corrupt(absl::string_view what) {
  return absl::DataLossError(absl::StrCat("model file: ", what));
}

void TensorToProto(const std::string& name, const std::vector<int64_t>& shape, const float* values,
                   int64_t n, glean::v1::Tensor* t) {
  t->set_name(name);
  for (int64_t s : shape) t->add_shape(s);
  t->mutable_values()->Add(values, values + n);
}

absl::Status CheckTensor(const glean::v1::Tensor& t, const std::string& name,
                         const std::vector<int64_t>& shape) {
  if (t.name() != name)
    return Corrupt(absl::StrCat("tensor '", t.name(), "' where '", name, "' belongs"));
  if (std::vector<int64_t>(t.shape().begin(), t.shape().end()) != shape) {
    return Corrupt(absl::StrCat("tensor '", name, "' has shape [", absl::StrJoin(t.shape(), ", "),
                                "]; the architecture needs [", absl::StrJoin(shape, ", "), "]"));
  }
  int64_t count = 1;
  for (int64_t s : shape) count *= s;
  if (t.values_size() != count) {
    return Corrupt(absl::StrCat("tensor '", name, "' has ", t.values_size(),
                                " values; its shape needs ", count));
  }
  for (int i = 0; i < t.values_size(); ++i) {
    if (!(std::abs(t.values(i)) <= kMaxAbsWeight)) {
      return Corrupt(absl::StrCat("tensor '", name, "' value ", i, " is ", t.values(i),
                                  "; need a finite |value| <= ", kMaxAbsWeight));
    }
  }
  return absl::OkStatus();
}

// The weight tensors of a model of `kind`, in file order.
std::vector<TensorSlot> WeightSlots(ModelKind kind, const NetworkSpec& spec) {
  if (kind == ModelKind::kGlean) return ParamLayout(spec).slots();
  return AutoregressiveLayout(kind, spec).slots();
}

// The shape of one layer's A: [T, sequences, 2Z] for glean, [1, sequences, 2Z] for si (the
// initial latent only).
std::vector<int64_t> AdaptationShape(ModelKind kind, const NetworkSpec& spec, int sequences,
                                     int64_t cols) {
  return {kind == ModelKind::kSi ? 1 : spec.timesteps, sequences, cols};
}

void ModelToProto(const Model& m, glean::v1::Model* p) {
  p->set_format(kFormat);
  p->set_name(m.name);
  p->set_kind(ModelKindName(m.kind));
  SpecToProto(m.spec, p->mutable_architecture());
  const ModelKind kind = m.kind;
  for (const TensorSlot& s : WeightSlots(kind, m.spec)) {
    std::vector<int64_t> shape = s.rows == 1 && s.name[0] == 'b'
                                     ? std::vector<int64_t>{s.cols}
                                     : std::vector<int64_t>{s.rows, s.cols};
    TensorToProto(s.name, shape, m.weights.data() + s.offset, s.size(), p->add_weights());
  }
  for (size_t l = 0; l < m.a.size(); ++l) {
    TensorToProto(absl::StrCat("A", l + 1),
                  AdaptationShape(kind, m.spec, m.sequences, m.a[l].cols()), m.a[l].data(),
                  m.a[l].size(), p->add_adaptation());
  }
  ProvenanceToProto(m, p->mutable_provenance());
  PlanDefaultsToProto(m.plan_defaults, p->mutable_plan_defaults());
}

absl::StatusOr<Model> ModelFromProto(const glean::v1::Model& p) {
  if (p.format() != kFormat) {
    return Corrupt(absl::StrCat("format is '", p.format(), "', not '", kFormat,
                                "' (not a glean model file?)"));
  }
  // Every writer sets these; a file without one is cut short or not ours.
  if (!p.has_architecture()) return Corrupt("architecture is missing");
  if (!p.has_provenance()) return Corrupt("provenance is missing");
  if (!p.has_plan_defaults()) return Corrupt("plan_defaults is missing");
  Model m;
  m.name = p.name();
  auto kind = ParseModelKind(p.kind(), "kind");
  if (!kind.ok()) return Corrupt(absl::StrCat("kind '", p.kind(), "' is not supported"));
  m.kind = *kind;
  auto spec = SpecFromProto(p.architecture(), *kind);
  if (!spec.ok()) return Corrupt(spec.status().message());
  m.spec = *std::move(spec);
  const std::vector<TensorSlot> slots = WeightSlots(*kind, m.spec);
  if (p.weights_size() != static_cast<int>(slots.size())) {
    return Corrupt(
        absl::StrCat(p.weights_size(), " weight tensors; the architecture needs ", slots.size()));
  }
  // Every tensor is checked before the weights are allocated, so the memory asked for is bounded
  // by the values the file really holds, not by what its architecture declares.
  for (size_t i = 0; i < slots.size(); ++i) {
    const TensorSlot& s = slots[i];
    std::vector<int64_t> shape =
        s.name[0] == 'b' ? std::vector<int64_t>{s.cols} : std::vector<int64_t>{s.rows, s.cols};
    GLEAN_RETURN_IF_ERROR(CheckTensor(p.weights(i), s.name, shape));
  }
  m.weights.resize(slots.back().offset + slots.back().size());
  for (size_t i = 0; i < slots.size(); ++i) {
    std::copy(p.weights(i).values().begin(), p.weights(i).values().end(),
              m.weights.begin() + slots[i].offset);
  }
  m.sequences = p.provenance().sequences();
  if (m.sequences < 1 || m.sequences > 1000000) {
    return Corrupt(absl::StrCat("provenance.sequences = ", m.sequences, "; need 1..1000000"));
  }
  const int a_layers = *kind == ModelKind::kFm ? 0 : m.spec.num_layers();
  if (p.adaptation_size() != a_layers) {
    return Corrupt(absl::StrCat(p.adaptation_size(), " adaptation tensors; the architecture has ",
                                m.spec.num_layers(), " layers",
                                *kind == ModelKind::kFm ? " and an fm model none" : ""));
  }
  for (int l = 0; l < a_layers; ++l) {
    const int cols = 2 * m.spec.layers[l].z_units;
    const std::vector<int64_t> shape = AdaptationShape(*kind, m.spec, m.sequences, cols);
    GLEAN_RETURN_IF_ERROR(CheckTensor(p.adaptation(l), absl::StrCat("A", l + 1), shape));
    MatR<float> a(shape[0] * m.sequences, cols);
    std::copy(p.adaptation(l).values().begin(), p.adaptation(l).values().end(), a.data());
    m.a.push_back(std::move(a));
  }
  const auto& pv = p.provenance();
  m.provenance.epochs = pv.epochs();
  m.provenance.seed = pv.seed();
  m.provenance.final_reconstruction = pv.final_reconstruction();
  m.provenance.final_kld.assign(pv.final_kld().begin(), pv.final_kld().end());
  m.provenance.dataset_path = pv.dataset_path();
  m.provenance.dataset_digest = pv.dataset_digest();
  m.provenance.config_text = pv.config_text();
  m.provenance.wall_time_s = pv.wall_time_s();
  m.provenance.glean_version = pv.glean_version();
  if (pv.has_sweep()) {
    m.provenance.sweep = {pv.sweep().sweep_id(),  pv.sweep().trial(), pv.sweep().grid(),
                          pv.sweep().criterion(), pv.sweep().why(),   pv.sweep().refit()};
  }
  m.plan_defaults = PlanDefaultsFromProto(p.plan_defaults());
  if (absl::Status s = CheckPlanDefaults(m.plan_defaults); !s.ok()) return Corrupt(s.message());
  return m;
}

void AdamToProto(const Adam<float>& adam, glean::v1::AdamState* p) {
  p->set_step(adam.step());
  p->mutable_m()->Add(adam.m().data(), adam.m().data() + adam.size());
  p->mutable_v()->Add(adam.v().data(), adam.v().data() + adam.size());
}

absl::Status AdamFromProto(const glean::v1::AdamState& p, absl::string_view what,
                           Adam<float>* adam) {
  if (p.m_size() != adam->size() || p.v_size() != adam->size() || p.step() < 0) {
    return absl::DataLossError(absl::StrCat("checkpoint: ", what, " Adam state has ", p.m_size(),
                                            "/", p.v_size(), " values; need ", adam->size()));
  }
  VecX<float> m = Eigen::Map<const VecX<float>>(p.m().data(), p.m_size());
  VecX<float> v = Eigen::Map<const VecX<float>>(p.v().data(), p.v_size());
  adam->Restore(p.step(), m, v);
  return absl::OkStatus();
}

std::string Sha256(absl::string_view bytes) {
  unsigned char digest[SHA256_DIGEST_LENGTH];
  ::SHA256(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), digest);
  return std::string(reinterpret_cast<const char*>(digest), sizeof(digest));
}

// The serialized field content_sha256 of a Model or a Checkpoint alone: what a writer appends
// after the content.
template <typename Message>
std::string DigestTrailer(absl::string_view content) {
  Message trailer;
  trailer.set_content_sha256(Sha256(content));
  return trailer.SerializeAsString();
}

// A file with a digest must end with it, over every byte before it. OK for a file without one.
template <typename Message>
bool DigestMatches(absl::string_view bytes, const Message& p) {
  if (p.content_sha256().empty()) return true;
  const size_t trailer = DigestTrailer<Message>("").size();
  return bytes.size() >= trailer &&
         bytes.substr(bytes.size() - trailer) ==
             DigestTrailer<Message>(bytes.substr(0, bytes.size() - trailer));
}

constexpr char kDigestMismatch[] = "the content digest does not match (a partial or altered file)";

absl::Status CheckDigest(absl::string_view bytes, const glean::v1::Model& p) {
  return DigestMatches(bytes, p) ? absl::OkStatus() : Corrupt(kDigestMismatch);
}

absl::Status CheckpointCorrupt(absl::string_view what) {
  return absl::DataLossError(absl::StrCat("checkpoint: ", what));
}

// A checkpoint's digest, or for one written before checkpoints had it, its every field.
absl::Status CheckCheckpointWhole(absl::string_view bytes, const glean::v1::Checkpoint& p) {
  if (!DigestMatches(bytes, p)) return CheckpointCorrupt(kDigestMismatch);
  if (!p.content_sha256().empty()) return absl::OkStatus();
  if (!p.has_model()) return CheckpointCorrupt("model is missing");
  if (!p.has_weights_adam()) return CheckpointCorrupt("weights_adam is missing");
  if (!p.has_adaptation_adam()) return CheckpointCorrupt("adaptation_adam is missing");
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<Model> ParseModel(absl::string_view bytes) {
  glean::v1::Model p;
  if (bytes.empty()) return Corrupt("empty file");
  if (static_cast<int64_t>(bytes.size()) > kMaxModelFileBytes) {
    return Corrupt(absl::StrCat(bytes.size(), " bytes; at most ", kMaxModelFileBytes));
  }
  if (!p.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
    return Corrupt(
        absl::StrCat("cannot parse ", bytes.size(), " bytes (truncated or not a model file)"));
  }
  GLEAN_RETURN_IF_ERROR(CheckDigest(bytes, p));
  return ModelFromProto(p);
}

std::string SerializeModel(const Model& model) {
  glean::v1::Model p;
  ModelToProto(model, &p);
  // Messages concatenate: the digest, appended last, is the file's last field.
  std::string bytes = p.SerializeAsString();
  return bytes + DigestTrailer<glean::v1::Model>(bytes);
}

absl::StatusOr<Model> ReadModelFile(absl::string_view path) {
  GLEAN_ASSIGN_OR_RETURN(std::string bytes, ReadFile(path, kMaxModelFileBytes));
  auto model = ParseModel(bytes);
  if (!model.ok())
    return absl::Status(model.status().code(), absl::StrCat(path, ": ", model.status().message()));
  return model;
}

absl::Status WriteModelFile(absl::string_view path, const Model& model) {
  return WriteFileAtomically(path, SerializeModel(model));
}

absl::StatusOr<Checkpoint> ParseCheckpoint(absl::string_view bytes) {
  glean::v1::Checkpoint p;
  if (static_cast<int64_t>(bytes.size()) > kMaxModelFileBytes) {
    return absl::DataLossError(
        absl::StrCat("checkpoint: ", bytes.size(), " bytes; at most ", kMaxModelFileBytes));
  }
  if (bytes.empty() || !p.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
    return absl::DataLossError(absl::StrCat("checkpoint: cannot parse ", bytes.size(), " bytes"));
  }
  GLEAN_RETURN_IF_ERROR(CheckCheckpointWhole(bytes, p));
  Checkpoint c;
  GLEAN_ASSIGN_OR_RETURN(c.model, ModelFromProto(p.model()));
  TrainOptions options;  // only the shapes matter here; the Adam options come from the config
  c.state = InitialStateFor(c.model.kind, c.model.spec, c.model.sequences, options);
  c.state.epoch = p.epoch();
  if (c.state.epoch < 0)
    return absl::DataLossError(absl::StrCat("checkpoint: epoch ", c.state.epoch));
  c.state.weights = Eigen::Map<const VecX<float>>(c.model.weights.data(), c.model.weights.size());
  c.state.a = c.model.a;
  GLEAN_RETURN_IF_ERROR(AdamFromProto(p.weights_adam(), "weights", &c.state.weights_adam));
  GLEAN_RETURN_IF_ERROR(AdamFromProto(p.adaptation_adam(), "adaptation", &c.state.a_adam));
  return c;
}

std::string SerializeCheckpoint(const Model& model, const TrainingState& state) {
  glean::v1::Checkpoint p;
  ModelToProto(model, p.mutable_model());
  p.set_epoch(state.epoch);
  AdamToProto(state.weights_adam, p.mutable_weights_adam());
  AdamToProto(state.a_adam, p.mutable_adaptation_adam());
  // As in a model file, the digest appended last is the file's last field.
  std::string bytes = p.SerializeAsString();
  return bytes + DigestTrailer<glean::v1::Checkpoint>(bytes);
}

}  // namespace glean::models
