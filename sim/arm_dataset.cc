#include "sim/arm_dataset.h"

#include <cmath>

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

}  // namespace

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
  RETURN_IF_ERROR(MakeDirectories(dir));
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
  RETURN_IF_ERROR(WriteFileAtomically(dir + "/" + name + ".csv", models::SequencesToCsv(raw)));
  RETURN_IF_ERROR(WriteFileAtomically(dir + "/" + name + ".npy", models::SerializeNpy(npy)));
  return WriteFileAtomically(dir + "/" + name + "_scenes.csv", ScenesToCsv(sequences));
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
  ASSIGN_OR_RETURN(std::string scenes, ReadFile(scenes_path));
  RETURN_IF_ERROR(ParseScenesCsv(scenes_path, scenes, &out));
  return out;
}

}  // namespace glean::sim
