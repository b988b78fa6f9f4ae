#include "sweep/sweep_directory.h"

#include <openssl/sha.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numeric>

#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "base/atomic_file.h"
#include "base/counter_rng.h"
#include "base/status_macros.h"
#include "google/protobuf/text_format.h"
#include "models/csv.h"
#include "models/dataset.h"
#include "models/io/text_proto.h"
#include "models/io/train_config.h"
#include "models/npy.h"
#include "sweep/sweep_grid.h"

namespace glean::sweep {
namespace {

using glean::v1::SweepConfig;
using glean::v1::SweepPlan;

std::string PlanPath(const std::string& dir) { return dir + "/plan.textproto"; }

std::string DirOf(const std::string& path) {
  const size_t slash = path.rfind('/');
  return slash == std::string::npos ? "." : path.substr(0, slash);
}

std::string Resolve(const std::string& base_dir, const std::string& path) {
  return !path.empty() && path[0] == '/' ? path : absl::StrCat(base_dir, "/", path);
}

std::string TextOf(const google::protobuf::Message& m) {
  std::string text;
  google::protobuf::TextFormat::PrintToString(m, &text);
  return text;
}

// The number held out: `sequences` or `fraction` of them (rounded, at least 1), leaving at least
// one to train on.
absl::StatusOr<int> HeldOutCount(const glean::v1::ValidationSplit& v, int total) {
  if (v.sequences() != 0 && v.fraction() != 0) {
    return absl::InvalidArgumentError(
        "sweep config: validation: gives both sequences and "
        "fraction; give one");
  }
  int count = v.sequences();
  if (count == 0) {
    const double fraction = v.fraction() == 0 ? 0.2 : v.fraction();
    if (!(fraction > 0 && fraction < 1)) {
      return absl::InvalidArgumentError(
          absl::StrCat("sweep config: validation.fraction = ", v.fraction(), "; need (0, 1)"));
    }
    count = std::max(1, static_cast<int>(std::lround(fraction * total)));
  }
  if (count < 1 || count >= total) {
    return absl::InvalidArgumentError(absl::StrCat("sweep config: validation holds out ", count,
                                                   " of ", total, " sequences; need 1..",
                                                   total - 1));
  }
  return count;
}

// The scene lines of the held-out sequences, from <stem>_scenes.csv beside the training data
// ("" when there is none).
absl::StatusOr<std::string> HeldOutScenes(const std::string& train_data, int sequences,
                                          const std::vector<int>& held_out) {
  const size_t dot = train_data.rfind('.');
  const std::string path = absl::StrCat(train_data.substr(0, dot), "_scenes.csv");
  if (::access(path.c_str(), R_OK) != 0) return std::string();
  GLEAN_ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  std::vector<std::string> lines = absl::StrSplit(text, '\n', absl::SkipWhitespace());
  if (static_cast<int>(lines.size()) != sequences + 1) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": ", lines.size() - 1, " scenes for ",
                                                   sequences, " sequences in ", train_data));
  }
  std::string out = lines[0] + "\n";
  for (int i : held_out) absl::StrAppend(&out, lines[i + 1], "\n");
  return out;
}

absl::StatusOr<SweepConfig> ReadSweepConfig(const std::string& path, std::string* text) {
  GLEAN_ASSIGN_OR_RETURN(*text, ReadFile(path));
  SweepConfig config;
  GLEAN_RETURN_IF_ERROR(
      models::ParseTextProto(*text, absl::StrCat("sweep config ", path), &config));
  if (config.name().empty()) return absl::InvalidArgumentError("sweep config: name is empty");
  if (!IsPlainName(config.name())) {
    return absl::InvalidArgumentError(absl::StrCat("sweep config: name '", config.name(),
                                                   "' may hold letters, digits, '_' and '-' only"));
  }
  if (config.base_config().empty()) {
    return absl::InvalidArgumentError("sweep config: base_config is empty");
  }
  if (config.epochs() < 0 || config.epochs() > 100000000) {
    return absl::InvalidArgumentError(
        absl::StrCat("sweep config: epochs = ", config.epochs(), "; need 0..100000000"));
  }
  const glean::v1::SweepScoring& s = config.scoring();
  if (s.runs() < 0 || s.runs() > 100) {
    return absl::InvalidArgumentError(
        absl::StrCat("sweep config: scoring.runs = ", s.runs(), "; need 0..100"));
  }
  if (s.iterations() < 0 || s.iterations() > 20000) {
    return absl::InvalidArgumentError(
        absl::StrCat("sweep config: scoring.iterations = ", s.iterations(), "; need 0..20000"));
  }
  for (const auto& mark : config.marks()) {
    if (!(std::isfinite(mark.meta_prior()) && mark.meta_prior() > 0)) {
      return absl::InvalidArgumentError(absl::StrCat("sweep config: marks '", mark.label(),
                                                     "': meta_prior = ", mark.meta_prior(),
                                                     "; need > 0"));
    }
  }
  return config;
}

// Trial i's training config: the base with the trial's meta-priors, w_I and seed, trained on the
// sweep's training split for the sweep's epochs; or, for its refit, on every sequence for the
// base config's epochs.
glean::v1::TrainConfig TrialConfig(const glean::v1::TrainConfig& base, const SweepConfig& config,
                                   const glean::v1::SweepTrial& trial, bool refit) {
  glean::v1::TrainConfig c = base;
  c.set_name(
      absl::StrCat(base.name(), "_", config.name(), refit ? "_refit_t" : "_t", trial.index()));
  for (int l = 0; l < trial.meta_prior_size(); ++l) {
    c.mutable_architecture()->mutable_layers(l)->set_meta_prior(trial.meta_prior(l));
  }
  c.mutable_architecture()->set_w_init(trial.w_init());
  c.set_seed(trial.seed());
  if (config.epochs() > 0 && !refit) c.set_epochs(config.epochs());
  if (c.checkpoint_interval() > c.epochs()) c.set_checkpoint_interval(c.epochs());
  c.set_train_data(refit ? "../../data/all.npy" : "../../data/train.npy");
  return c;
}

std::string TrialConfigText(const glean::v1::TrainConfig& base, const SweepConfig& config,
                            const glean::v1::SweepTrial& trial) {
  return absl::StrCat("# Trial ", trial.index(), " of sweep ", config.name(),
                      " (written by glean sweep).\n",
                      TextOf(TrialConfig(base, config, trial, false)));
}

// The values of the training data as its file holds them: raw for a CSV, encoded for an .npy.
// Values computed from them (a CSV's encoding, an .npy's decoding) may differ in the last bit
// from one build or CPU to another, and the id must not.
std::string DataDigest(const std::string& path, const models::Dataset& data) {
  return models::DigestOf(absl::EndsWith(path, ".csv") ? data.raw : data.encoded);
}

// The id covers what decides the results: the config, the base config and the data.
std::string SweepId(const SweepConfig& config, const std::string& base_text,
                    const std::string& data_digest, bool simulated) {
  const std::string digest_input = absl::StrCat(TextOf(config), "\n", base_text, "\n", data_digest,
                                                "\n", simulated ? "in glean-sim" : "offline");
  unsigned char sha[SHA256_DIGEST_LENGTH];
  ::SHA256(reinterpret_cast<const unsigned char*>(digest_input.data()), digest_input.size(), sha);
  return absl::StrCat(
      config.name(), "-",
      absl::BytesToHexString(absl::string_view(reinterpret_cast<const char*>(sha), 6)));
}

// The sequences not marked in `skip`, as one [S, T, C] array.
models::NpyArray Stack(const std::vector<models::MatR<double>>& sequences,
                       const std::vector<bool>& skip) {
  models::NpyArray out;
  int64_t kept = 0;
  for (size_t i = 0; i < sequences.size(); ++i) {
    if (skip[i]) continue;
    const models::MatR<double>& e = sequences[i];
    out.values.insert(out.values.end(), e.data(), e.data() + e.size());
    ++kept;
  }
  out.shape = {kept, sequences[0].rows(), sequences[0].cols()};
  return out;
}

absl::Status WriteLayout(const std::string& dir, const SweepPlan& plan,
                         const std::string& config_text, const glean::v1::TrainConfig& base,
                         const models::Dataset& data) {
  GLEAN_RETURN_IF_ERROR(MakeDirectories(dir + "/data"));
  GLEAN_RETURN_IF_ERROR(WriteFileAtomically(dir + "/sweep.textproto", config_text));
  GLEAN_RETURN_IF_ERROR(
      WriteFileAtomically(dir + "/base_config.textproto", plan.base_config_text()));
  std::vector<bool> held(data.encoded.size(), false);
  std::vector<models::Trajectory> validation;
  for (int i : plan.validation_sequences()) {
    held[i] = true;
    validation.push_back(data.raw[i]);
  }
  GLEAN_RETURN_IF_ERROR(WriteFileAtomically(dir + "/data/train.npy",
                                            models::SerializeNpy(Stack(data.encoded, held))));
  GLEAN_RETURN_IF_ERROR(
      WriteFileAtomically(ValidationPath(dir), models::SequencesToCsv(validation)));
  std::vector<int> held_out(plan.validation_sequences().begin(), plan.validation_sequences().end());
  GLEAN_ASSIGN_OR_RETURN(std::string scenes,
                         HeldOutScenes(plan.train_data(), plan.sequences(), held_out));
  if (!scenes.empty()) {
    GLEAN_RETURN_IF_ERROR(WriteFileAtomically(ValidationScenesPath(dir), scenes));
  }
  for (const glean::v1::SweepTrial& t : plan.trials()) {
    GLEAN_RETURN_IF_ERROR(MakeDirectories(TrialDir(dir, t.index())));
    GLEAN_RETURN_IF_ERROR(WriteFileAtomically(TrialConfigPath(dir, t.index()),
                                              TrialConfigText(base, plan.config(), t)));
  }
  return WriteFileAtomically(PlanPath(dir), TextOf(plan));
}

}  // namespace

bool IsPlainName(absl::string_view name) {
  if (name.empty()) return false;
  for (char c : name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  }
  return true;
}

std::vector<int> ValidationIndices(int sequences, int count, uint64_t seed) {
  std::vector<int> order(sequences);
  std::iota(order.begin(), order.end(), 0);
  const CounterRng rng(seed, /*stream=*/0x5357454550ULL);  // "SWEEP"
  for (int i = sequences - 1; i > 0; --i) {
    std::swap(order[i], order[rng.Bits(i) % static_cast<uint64_t>(i + 1)]);
  }
  order.resize(count);
  std::sort(order.begin(), order.end());
  return order;
}

std::string TrialDir(const std::string& dir, int index) {
  return absl::StrCat(dir, "/trials/", index);
}
std::string TrialConfigPath(const std::string& dir, int index) {
  return TrialDir(dir, index) + "/config.textproto";
}
std::string TrialTrainDir(const std::string& dir, int index) {
  return TrialDir(dir, index) + "/train";
}
std::string TrialResultPath(const std::string& dir, int index) {
  return TrialDir(dir, index) + "/result.textproto";
}
std::string TrialLogPath(const std::string& dir, int index) {
  return TrialDir(dir, index) + "/log.txt";
}
std::string ValidationPath(const std::string& dir) { return dir + "/data/validation.csv"; }
std::string ValidationScenesPath(const std::string& dir) {
  return dir + "/data/validation_scenes.csv";
}

int RefitIndex(const SweepPlan& plan) { return plan.trials_size(); }

absl::Status PrepareRefit(const std::string& dir, const SweepPlan& plan, int winner) {
  if (winner < 0 || winner >= plan.trials_size() || plan.trials(winner).index() != winner) {
    return absl::InvalidArgumentError(
        absl::StrCat("--refit: sweep ", plan.id(), " has no trial ", winner));
  }
  glean::v1::TrainConfig base;
  GLEAN_RETURN_IF_ERROR(models::ParseTextProto(plan.base_config_text(), PlanPath(dir), &base));
  const std::string text =
      absl::StrCat("# The refit of trial ", winner, " of sweep ", plan.name(),
                   " on all its sequences (written by glean sweep --refit).\n",
                   TextOf(TrialConfig(base, plan.config(), plan.trials(winner), true)));
  const std::string refit_dir = TrialDir(dir, RefitIndex(plan));
  const std::string config_path = TrialConfigPath(dir, RefitIndex(plan));
  if (absl::StatusOr<std::string> existing = ReadFile(config_path);
      existing.ok() && *existing != text) {
    return absl::FailedPreconditionError(absl::StrCat(config_path, " is not the refit of trial ",
                                                      winner, " (the winner changed); remove ",
                                                      refit_dir, " to refit it"));
  }
  // Written once, as the trials' split is: a refit resumed by another build trains on the same
  // bits. The data is read only then, and checked against the id as it is.
  const std::string all = dir + "/data/all.npy";
  if (::access(all.c_str(), F_OK) != 0) {
    GLEAN_ASSIGN_OR_RETURN(models::TrainConfig parsed,
                           models::ParseTrainConfig(plan.base_config_text(), dir));
    GLEAN_ASSIGN_OR_RETURN(
        models::Dataset data,
        models::LoadDataset(plan.train_data(), parsed.spec.codec, parsed.spec.timesteps));
    if (SweepId(plan.config(), plan.base_config_text(), DataDigest(plan.train_data(), data),
                !plan.sim_address().empty()) != plan.id()) {
      return absl::FailedPreconditionError(absl::StrCat("--refit: ", plan.train_data(),
                                                        " is not the data sweep ", plan.id(),
                                                        " was made from (it changed since)"));
    }
    GLEAN_RETURN_IF_ERROR(WriteFileAtomically(
        all,
        models::SerializeNpy(Stack(data.encoded, std::vector<bool>(data.encoded.size(), false)))));
  }
  GLEAN_RETURN_IF_ERROR(MakeDirectories(refit_dir));
  return WriteFileAtomically(config_path, text);
}

absl::StatusOr<SweepPlan> ReadSweepPlan(const std::string& dir) {
  const std::string path = PlanPath(dir);
  GLEAN_ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  SweepPlan plan;
  GLEAN_RETURN_IF_ERROR(models::ParseTextProto(text, path, &plan));
  if (plan.id().empty() || plan.trials_size() == 0) {
    return absl::DataLossError(absl::StrCat(path, ": no sweep id or no trials"));
  }
  return plan;
}

absl::StatusOr<SweepPlan> PrepareSweep(const SweepRequest& request) {
  std::string config_text;
  GLEAN_ASSIGN_OR_RETURN(SweepConfig config, ReadSweepConfig(request.config_path, &config_text));
  const std::string base_path = Resolve(DirOf(request.config_path), config.base_config());
  GLEAN_ASSIGN_OR_RETURN(std::string base_text, ReadFile(base_path));
  GLEAN_ASSIGN_OR_RETURN(models::TrainConfig base, models::ReadTrainConfig(base_path));
  if (base.kind != models::ModelKind::kGlean) {
    return absl::InvalidArgumentError(absl::StrCat(
        base_path, ": kind is not 'glean'; a meta-prior sweep trains PV-RNNs (GLean)"));
  }
  glean::v1::TrainConfig base_proto;
  GLEAN_RETURN_IF_ERROR(models::ParseTextProto(base_text, base_path, &base_proto));
  GLEAN_ASSIGN_OR_RETURN(std::vector<glean::v1::SweepTrial> trials,
                         ExpandTrials(config, base_proto));
  if (!config.train_data().empty()) {
    base.train_data = Resolve(DirOf(request.config_path), config.train_data());
  }
  GLEAN_ASSIGN_OR_RETURN(models::Dataset data, models::LoadDataset(base.train_data, base.spec.codec,
                                                                   base.spec.timesteps));
  const int total = static_cast<int>(data.encoded.size());
  GLEAN_ASSIGN_OR_RETURN(int held_out, HeldOutCount(config.validation(), total));

  SweepPlan plan;
  plan.set_name(config.name());
  *plan.mutable_config() = config;
  plan.set_base_config_text(base_text);
  plan.set_train_data(RealPath(base.train_data).value_or(base.train_data));
  plan.set_sequences(total);
  for (int i : ValidationIndices(total, held_out, config.validation().seed())) {
    plan.add_validation_sequences(i);
  }
  for (auto& t : trials) *plan.add_trials() = std::move(t);
  glean::v1::SweepCriterion criterion = config.scoring().criterion();
  if (criterion == glean::v1::SWEEP_CRITERION_UNSPECIFIED) {
    criterion = request.sim_address.empty() ? glean::v1::LOWEST_RMSE : glean::v1::HIGHEST_SUCCESS;
  }
  if (!request.sim_address.empty() && base.spec.codec.raw_dims() != 17) {
    return absl::InvalidArgumentError(absl::StrCat("--sim: ", base_path, " declares ",
                                                   base.spec.codec.raw_dims(),
                                                   " dims; glean-sim executes the arm's 17"));
  }
  if (criterion == glean::v1::HIGHEST_SUCCESS && request.sim_address.empty()) {
    return absl::InvalidArgumentError(
        "sweep config: scoring.criterion HIGHEST_SUCCESS needs --sim (a glean-sim to score in)");
  }
  plan.set_criterion(criterion);
  plan.set_sim_address(request.sim_address);
  plan.set_id(
      SweepId(config, base_text, DataDigest(base.train_data, data), !request.sim_address.empty()));

  absl::StatusOr<SweepPlan> existing = ReadSweepPlan(request.out_dir);
  if (existing.ok()) {
    if (!request.resume) {
      return absl::AlreadyExistsError(absl::StrCat(request.out_dir, " holds sweep ", existing->id(),
                                                   "; --resume continues it"));
    }
    if (existing->sim_address().empty() != request.sim_address.empty()) {
      return absl::FailedPreconditionError(absl::StrCat(
          request.out_dir, " holds sweep ", existing->id(), ", scored ",
          existing->sim_address().empty() ? "offline; resume it without --sim"
                                          : "in glean-sim; resume it with --sim HOST:PORT"));
    }
    if (existing->id() != plan.id()) {
      return absl::FailedPreconditionError(absl::StrCat(
          request.out_dir, " holds sweep ", existing->id(), ", but ", request.config_path,
          " makes sweep ", plan.id(), " (the config, its base config or the data changed)"));
    }
    // The simulator may listen elsewhere now; the trials still to run score there.
    if (existing->sim_address() != request.sim_address) {
      existing->set_sim_address(request.sim_address);
      GLEAN_RETURN_IF_ERROR(WriteFileAtomically(PlanPath(request.out_dir), TextOf(*existing)));
    }
    return *existing;
  }
  if (!absl::IsNotFound(existing.status())) return existing.status();
  GLEAN_RETURN_IF_ERROR(WriteLayout(request.out_dir, plan, config_text, base_proto, data));
  return plan;
}

}  // namespace glean::sweep
