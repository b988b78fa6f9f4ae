// The arm demonstration datasets on disk. For a split `name` (train, test) in a directory:
//   <name>.csv         raw values, the dataset layout of models/csv.h (t, s0_d0 .. sN_d16)
//   <name>.npy         the same softmax-encoded with ArmCodec(), shape [N, 80, 170], as the
//                      reference datasets
//   <name>_scenes.csv  one row per sequence: its task, object positions (cm), scene seed,
//                      grasp frame and last moving frame
//   <name>_variations.csv  only for demonstrations that recover (DemoVariation): per sequence
//                      the variation drawn (seed, joint noise, grasp aim, block move), whether
//                      the move was applied, and where the grasped block sat in the gripper
// Part of the glean-sim tool (it uses glean::models for the codec and the file formats).
#ifndef GLEAN_SIM_ARM_DATASET_H_
#define GLEAN_SIM_ARM_DATASET_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "models/codec.h"
#include "sim/arm_frame.h"
#include "sim/scene.h"
#include "sim/sequence_generator.h"

namespace glean::sim {

// The arm models' codec: 17 dims, each 10 bins on [-30, 120] with sigma 220
// (models/configs/arm_*.textproto).
models::Codec ArmCodec();

// Writes the files of `name` into `dir` (created if missing), each atomically.
absl::Status WriteArmDataset(const std::string& dir, const std::string& name,
                             const std::vector<ArmSequence>& sequences);

// Reads <name>.csv and <name>_scenes.csv back; errors name the file, the line and the field.
absl::StatusOr<std::vector<ArmSequence>> ReadArmDataset(const std::string& dir,
                                                        const std::string& name);

// The text of a variations file, and its parser (into sequences read already).
std::string VariationsToCsv(const std::vector<ArmSequence>& sequences);
absl::Status ParseVariationsCsv(absl::string_view name, absl::string_view text,
                                std::vector<ArmSequence>* sequences);

// The text of a scenes file, and its parser.
std::string ScenesToCsv(const std::vector<ArmSequence>& sequences);
absl::Status ParseScenesCsv(absl::string_view name, absl::string_view text,
                            std::vector<ArmSequence>* sequences);

}  // namespace glean::sim

#endif  // GLEAN_SIM_ARM_DATASET_H_
