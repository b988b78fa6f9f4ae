// Conversion of the architecture between its proto and NetworkSpec (shared by model files and
// training configs).
#ifndef GLEAN_MODELS_IO_ARCHITECTURE_PROTO_H_
#define GLEAN_MODELS_IO_ARCHITECTURE_PROTO_H_

#include "absl/status/statusor.h"
#include "glean/v1/model.pb.h"
#include "models/model.h"

namespace glean::models {

// Validates the result for a model of `kind`; errors name the field and the value.
absl::StatusOr<NetworkSpec> SpecFromProto(const glean::v1::Architecture& proto,
                                          ModelKind kind = ModelKind::kGlean);
void SpecToProto(const NetworkSpec& spec, glean::v1::Architecture* proto);

PlanDefaults PlanDefaultsFromProto(const glean::v1::PlanDefaults& proto);
void PlanDefaultsToProto(const PlanDefaults& defaults, glean::v1::PlanDefaults* proto);

// The model's training provenance, with its trained sequence count.
void ProvenanceToProto(const Model& model, glean::v1::TrainingProvenance* proto);

}  // namespace glean::models

#endif  // GLEAN_MODELS_IO_ARCHITECTURE_PROTO_H_
