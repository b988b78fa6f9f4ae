#include "models/io/train_config.h"

#include <cmath>
#include <string>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "base/atomic_file.h"
#include "base/status_macros.h"
#include "glean/v1/model.pb.h"
#include "models/input_limits.h"
#include "models/io/architecture_proto.h"
#include "models/io/text_proto.h"
#include "models/plan.h"

namespace glean::models {
namespace {

absl::Status Bad(absl::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat("training config: ", what));
}

}  // namespace

absl::StatusOr<TrainConfig> ParseTrainConfig(absl::string_view text, absl::string_view base_dir) {
  glean::v1::TrainConfig p;
  GLEAN_RETURN_IF_ERROR(ParseTextProto(text, "training config", &p));

  TrainConfig c;
  c.text = std::string(text);
  c.name = p.name();
  if (c.name.empty()) return Bad("name is empty");
  if (!p.kind().empty()) {
    auto kind = ParseModelKind(p.kind(), "kind");
    if (!kind.ok()) return Bad(kind.status().message());
    c.kind = *kind;
  }
  const bool autoregressive = c.kind != ModelKind::kGlean;
  if (p.has_closed_loop_ratio()) {
    if (!autoregressive) return Bad("closed_loop_ratio applies to kind 'fm' and 'si' only");
    if (!(p.closed_loop_ratio() >= 0 && p.closed_loop_ratio() <= 1)) {
      return Bad(absl::StrCat("closed_loop_ratio = ", p.closed_loop_ratio(), "; need [0, 1]"));
    }
    c.options.closed_loop_ratio = p.closed_loop_ratio();
  }
  if (p.gradient_clip_norm() != 0) {
    if (!autoregressive) return Bad("gradient_clip_norm applies to kind 'fm' and 'si' only");
    if (!(p.gradient_clip_norm() > 0) || !std::isfinite(p.gradient_clip_norm())) {
      return Bad(absl::StrCat("gradient_clip_norm = ", p.gradient_clip_norm(),
                              "; need >= 0 (0: no clipping)"));
    }
    c.options.gradient_clip_norm = p.gradient_clip_norm();
  }
  if (p.has_initial_frame_weight()) {
    if (autoregressive) return Bad("initial_frame_weight applies to kind 'glean' only");
    if (!(p.initial_frame_weight() > 0) || !std::isfinite(p.initial_frame_weight())) {
      return Bad(absl::StrCat("initial_frame_weight = ", p.initial_frame_weight(), "; need > 0"));
    }
    c.options.initial_frame_weight = p.initial_frame_weight();
  }
  auto spec = SpecFromProto(p.architecture(), c.kind);
  if (!spec.ok()) return Bad(spec.status().message());
  c.spec = *std::move(spec);
  c.options.learning_rate = p.learning_rate();
  if (!(p.learning_rate() > 0 && p.learning_rate() < 10)) {
    return Bad(absl::StrCat("learning_rate = ", p.learning_rate(), "; need (0, 10)"));
  }
  c.options.adam_epsilon = p.adam_epsilon();
  if (!(p.adam_epsilon() >= 0) || !std::isfinite(p.adam_epsilon())) {
    return Bad(absl::StrCat("adam_epsilon = ", p.adam_epsilon(),
                            "; need a finite value >= 0 (0: learning_rate / 10)"));
  }
  c.epochs = p.epochs();
  if (c.epochs < 1 || c.epochs > kMaxEpochs)
    return Bad(absl::StrCat("epochs = ", c.epochs, "; need 1..", kMaxEpochs));
  c.options.dropout = p.dropout();
  if (!(p.dropout() >= 0 && p.dropout() < 1))
    return Bad(absl::StrCat("dropout = ", p.dropout(), "; need [0, 1)"));
  c.options.seed = p.seed();
  c.options.batch_shards = p.batch_shards() == 0 ? 2 : p.batch_shards();
  if (c.options.batch_shards < 1 || c.options.batch_shards > 256) {
    return Bad(absl::StrCat("batch_shards = ", p.batch_shards(), "; need 1..256"));
  }
  c.checkpoint_interval = p.checkpoint_interval();
  if (c.checkpoint_interval < 0) {
    return Bad(absl::StrCat("checkpoint_interval = ", c.checkpoint_interval, "; need >= 0"));
  }
  c.progress_interval = p.progress_interval() == 0 ? 100 : p.progress_interval();
  if (c.progress_interval < 1)
    return Bad(absl::StrCat("progress_interval = ", p.progress_interval(), "; need >= 1"));
  if (p.train_data().empty()) return Bad("train_data is empty");
  c.train_data = absl::StartsWith(p.train_data(), "/") || base_dir.empty()
                     ? p.train_data()
                     : absl::StrCat(base_dir, "/", p.train_data());
  c.plan_defaults = PlanDefaultsFromProto(p.plan_defaults());
  if (absl::Status s = CheckPlanDefaults(c.plan_defaults); !s.ok()) return Bad(s.message());
  return c;
}

absl::StatusOr<TrainConfig> ReadTrainConfig(absl::string_view path) {
  GLEAN_ASSIGN_OR_RETURN(std::string text, ReadFile(path, kMaxTrainConfigBytes));
  const size_t slash = path.rfind('/');
  const std::string dir =
      slash == absl::string_view::npos ? "." : std::string(path.substr(0, slash));
  auto config = ParseTrainConfig(text, dir);
  if (!config.ok())
    return absl::Status(config.status().code(),
                        absl::StrCat(path, ": ", config.status().message()));
  return config;
}

}  // namespace glean::models
