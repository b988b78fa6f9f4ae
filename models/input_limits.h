// The bounds on what an input file (a model file, a checkpoint, a training config, a dataset) may
// ask for, in one place (docs/numerics.md, "Limits on input files"). Each is generous for real
// use (the paper's largest network has under 10^5 weights) and keeps every size product within
// 64-bit arithmetic and the memory of one machine.
#ifndef GLEAN_MODELS_INPUT_LIMITS_H_
#define GLEAN_MODELS_INPUT_LIMITS_H_

#include <cstdint>

namespace glean::models {

// Architecture (model files and training configs).
inline constexpr int kMaxLayers = 16;
inline constexpr int kMaxNeurons = 4096;  // |d^l| per layer
inline constexpr int kMaxZUnits = 4096;   // |z^l| per layer
inline constexpr int kMaxRawDims = 1024;  // raw dims of a frame
inline constexpr int kMaxBins = 1000;     // softmax bins per dim
inline constexpr int kMaxTimesteps = 100000;
// Weights of one network: 2^26 floats are 256 MiB, so that a checkpoint (the weights and both
// Adam moments) stays far inside the 2 GiB a protobuf message may hold.
inline constexpr int64_t kMaxParameters = int64_t{1} << 26;

// The largest |value| of a weight or of A in a model file or a checkpoint. Trained weights are
// of order 1 (every shipped model's are under 100); a value near float's maximum turns the first
// product into Inf and the plan into NaN.
inline constexpr double kMaxAbsWeight = 1e6;

// Training configs: 100 times the longest shipped training (100,000 epochs).
inline constexpr int64_t kMaxEpochs = 10000000;

// Datasets (.csv and .npy). The shipped ones are about 2 MB and 3 * 10^5 values.
inline constexpr int64_t kMaxDatasetBytes = int64_t{256} << 20;
inline constexpr int kMaxCsvColumns = 65536;
inline constexpr int kMaxCsvRows = kMaxTimesteps;  // one row per step, under the header
inline constexpr int64_t kMaxDatasetValues = int64_t{1} << 24;

// File sizes, checked before a file is read. A model file or a checkpoint is one protobuf
// message, which cannot exceed 2^31 - 1 bytes.
inline constexpr int64_t kMaxModelFileBytes = 2147483647;
inline constexpr int64_t kMaxTrainConfigBytes = int64_t{1} << 20;  // text format, 1 MiB

}  // namespace glean::models

#endif  // GLEAN_MODELS_INPUT_LIMITS_H_
