#include "sim/arm_dataset.h"

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "absl/strings/escaping.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "base/atomic_file.h"
#include "base/status_macros.h"
#include "models/csv.h"
#include "models/npy.h"

namespace glean::sim {
namespace {

constexpr char kScenesHeader[] =
    "index,task_block,task_disc,block0_x_cm,block0_y_cm,block1_x_cm,block1_y_cm,disc0_x_cm,"
    "disc0_y_cm,disc1_x_cm,disc1_y_cm,scene_seed,grasp_frame,last_moving_frame";
constexpr char kVariationsHeader[] =
    "index,seed,joint_noise_deg,grasp_aim_cm,move_frame,move_dy_cm,move_applied,"
    "grasp_offset_x_cm,grasp_offset_y_cm,grasp_offset_z_cm";

}  // namespace

std::string VariationsToCsv(const std::vector<ArmSequence>& sequences) {
  std::string out = absl::StrCat(kVariationsHeader, "\n");
  for (size_t i = 0; i < sequences.size(); ++i) {
    const ArmSequence& s = sequences[i];
    const DemoVariation& v = s.variation;
    absl::StrAppendFormat(&out, "%d,%d,%.17g,%.17g,%d,%.17g,%d,%.17g,%.17g,%.17g\n", i, v.seed,
                          v.joint_noise_deg, v.grasp_offset_cm, v.move_frame, v.move_dy_cm,
                          s.move_applied ? 1 : 0, s.grasp_offset_cm.x(), s.grasp_offset_cm.y(),
                          s.grasp_offset_cm.z());
  }
  return out;
}

absl::Status ParseVariationsCsv(absl::string_view name, absl::string_view text,
                                std::vector<ArmSequence>* sequences) {
  std::vector<absl::string_view> lines = absl::StrSplit(text, '\n', absl::SkipEmpty());
  if (lines.empty() || absl::StripSuffix(lines[0], "\r") != kVariationsHeader) {
    return absl::InvalidArgumentError(absl::StrCat(name, ": line 1 is not the variations header"));
  }
  if (lines.size() - 1 != sequences->size()) {
    return absl::InvalidArgumentError(absl::StrCat(name, ": ", lines.size() - 1, " variations for ",
                                                   sequences->size(), " sequences"));
  }
  for (size_t i = 1; i < lines.size(); ++i) {
    std::vector<absl::string_view> f = absl::StrSplit(absl::StripSuffix(lines[i], "\r"), ',');
    if (f.size() != 10) {
      return absl::InvalidArgumentError(
          absl::StrCat(name, ": line ", i + 1, " has ", f.size(), " fields, need 10"));
    }
    auto bad = [&](int field) {
      return absl::InvalidArgumentError(absl::StrCat(name, ": line ", i + 1, " field ", field + 1,
                                                     " = '", absl::CHexEscape(f[field]),
                                                     "' is not a number"));
    };
    ArmSequence& s = (*sequences)[i - 1];
    DemoVariation& v = s.variation;
    int applied = 0, index = 0;
    double d[6];
    if (!absl::SimpleAtoi(f[0], &index) || index != static_cast<int>(i - 1)) return bad(0);
    if (!absl::SimpleAtoi(f[1], &v.seed)) return bad(1);
    if (!absl::SimpleAtoi(f[4], &v.move_frame)) return bad(4);
    if (!absl::SimpleAtoi(f[6], &applied) || (applied != 0 && applied != 1)) return bad(6);
    const int doubles[6] = {2, 3, 5, 7, 8, 9};
    for (int k = 0; k < 6; ++k) {
      if (!absl::SimpleAtod(f[doubles[k]], &d[k]) || !std::isfinite(d[k])) return bad(doubles[k]);
    }
    v.joint_noise_deg = d[0], v.grasp_offset_cm = d[1], v.move_dy_cm = d[2];
    s.move_applied = applied == 1;
    s.grasp_offset_cm = Eigen::Vector3d(d[3], d[4], d[5]);
  }
  return absl::OkStatus();
}

models::Codec ArmCodec() {
  std::vector<models::DimCodec> dims;
  for (int j = 0; j < kFrameDims; ++j) {
    models::DimCodec d;
    d.name = kDimNames[j];
    d.unit = kDimUnits[j];
    d.min = -30;
    d.max = 120;
    d.sigma = 220;
    d.bins = 10;
    dims.push_back(d);
  }
  return models::Codec(std::move(dims));
}

std::string ScenesToCsv(const std::vector<ArmSequence>& sequences) {
  std::string out = absl::StrCat(kScenesHeader, "\n");
  for (size_t i = 0; i < sequences.size(); ++i) {
    const ArmSequence& s = sequences[i];
    absl::StrAppendFormat(&out, "%d,%d,%d", i, s.scene.task.block, s.scene.task.disc);
    for (const auto& p : s.scene.block_xy_cm)
      absl::StrAppendFormat(&out, ",%.17g,%.17g", p.x(), p.y());
    for (const auto& p : s.scene.disc_xy_cm)
      absl::StrAppendFormat(&out, ",%.17g,%.17g", p.x(), p.y());
    absl::StrAppendFormat(&out, ",%d,%d,%d\n", s.scene_seed, s.grasp_frame, s.last_moving_frame);
  }
  return out;
}

absl::Status ParseScenesCsv(absl::string_view name, absl::string_view text,
                            std::vector<ArmSequence>* sequences) {
  std::vector<absl::string_view> lines = absl::StrSplit(text, '\n', absl::SkipEmpty());
  if (lines.empty() || absl::StripSuffix(lines[0], "\r") != kScenesHeader) {
    return absl::InvalidArgumentError(absl::StrCat(name, ": line 1 is not the scenes header"));
  }
  if (lines.size() - 1 != sequences->size()) {
    return absl::InvalidArgumentError(absl::StrCat(name, ": ", lines.size() - 1, " scenes for ",
                                                   sequences->size(), " sequences"));
  }
  for (size_t i = 1; i < lines.size(); ++i) {
    std::vector<absl::string_view> f = absl::StrSplit(absl::StripSuffix(lines[i], "\r"), ',');
    if (f.size() != 14) {
      return absl::InvalidArgumentError(
          absl::StrCat(name, ": line ", i + 1, " has ", f.size(), " fields, need 14"));
    }
    ArmSequence& s = (*sequences)[i - 1];
    int ints[3];
    double xy[8];
    auto bad = [&](int field) {
      return absl::InvalidArgumentError(absl::StrCat(name, ": line ", i + 1, " field ", field + 1,
                                                     " = '", f[field], "' is not a number"));
    };
    for (int k = 0; k < 3; ++k) {
      if (!absl::SimpleAtoi(f[k], &ints[k])) return bad(k);
    }
    for (int k = 0; k < 8; ++k) {
      if (!absl::SimpleAtod(f[3 + k], &xy[k]) || !std::isfinite(xy[k])) return bad(3 + k);
    }
    if (!absl::SimpleAtoi(f[11], &s.scene_seed)) return bad(11);
    if (!absl::SimpleAtoi(f[12], &s.grasp_frame)) return bad(12);
    if (!absl::SimpleAtoi(f[13], &s.last_moving_frame)) return bad(13);
    s.scene.task = Task{ints[1], ints[2]};
    s.scene.block_xy_cm = {Eigen::Vector2d(xy[0], xy[1]), Eigen::Vector2d(xy[2], xy[3])};
    s.scene.disc_xy_cm = {Eigen::Vector2d(xy[4], xy[5]), Eigen::Vector2d(xy[6], xy[7])};
    absl::Status valid = ValidateScene(s.scene);
    if (!valid.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat(name, ": line ", i + 1, ": ", valid.message()));
    }
  }
  return absl::OkStatus();
}

absl::Status WriteArmDataset(const std::string& dir, const std::string& name,
                             const std::vector<ArmSequence>& sequences) {
  GLEAN_RETURN_IF_ERROR(MakeDirectories(dir));
  const models::Codec codec = ArmCodec();
  std::vector<models::Trajectory> raw;
  models::NpyArray npy;
  npy.shape = {static_cast<int64_t>(sequences.size()), kPlanFrames, codec.channels()};
  for (size_t i = 0; i < sequences.size(); ++i) {
    const FrameMatrix& f = sequences[i].frames;
    if (f.rows() != kPlanFrames || f.cols() != kFrameDims) {
      return absl::InvalidArgumentError(
          absl::StrCat("sequence ", i, " has shape [", f.rows(), ", ", f.cols(), "]"));
    }
    raw.push_back(f);
    absl::StatusOr<models::MatR<double>> enc = codec.Encode(raw.back());
    if (!enc.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("sequence ", i, ": ", enc.status().message()));
    }
    npy.values.insert(npy.values.end(), enc->data(), enc->data() + enc->size());
  }
  GLEAN_RETURN_IF_ERROR(
      WriteFileAtomically(dir + "/" + name + ".csv", models::SequencesToCsv(raw)));
  GLEAN_RETURN_IF_ERROR(WriteFileAtomically(dir + "/" + name + ".npy", models::SerializeNpy(npy)));
  GLEAN_RETURN_IF_ERROR(
      WriteFileAtomically(dir + "/" + name + "_scenes.csv", ScenesToCsv(sequences)));
  bool varied = false;
  for (const ArmSequence& s : sequences) varied = varied || s.variation.any();
  if (!varied) return absl::OkStatus();
  return WriteFileAtomically(dir + "/" + name + "_variations.csv", VariationsToCsv(sequences));
}

absl::StatusOr<std::vector<ArmSequence>> ReadArmDataset(const std::string& dir,
                                                        const std::string& name) {
  const std::string csv_path = dir + "/" + name + ".csv";
  const std::string scenes_path = dir + "/" + name + "_scenes.csv";
  absl::StatusOr<std::vector<models::Trajectory>> raw = models::ReadSequencesCsv(csv_path);
  if (!raw.ok()) return raw.status();
  std::vector<ArmSequence> out(raw->size());
  for (size_t i = 0; i < raw->size(); ++i) {
    if ((*raw)[i].cols() != kFrameDims) {
      return absl::InvalidArgumentError(
          absl::StrCat(csv_path, ": sequence ", i, " has ", (*raw)[i].cols(), " dims, need 17"));
    }
    out[i].frames = (*raw)[i];
  }
  GLEAN_ASSIGN_OR_RETURN(std::string scenes, ReadFile(scenes_path));
  GLEAN_RETURN_IF_ERROR(ParseScenesCsv(scenes_path, scenes, &out));
  const std::string variations_path = dir + "/" + name + "_variations.csv";
  if (std::filesystem::exists(variations_path)) {
    GLEAN_ASSIGN_OR_RETURN(std::string variations, ReadFile(variations_path));
    GLEAN_RETURN_IF_ERROR(ParseVariationsCsv(variations_path, variations, &out));
  }
  return out;
}

}  // namespace glean::sim
