// Eigen aliases used across models/. Activations are row-major [rows, units] so that the rows of
// one time step form one contiguous block.
#ifndef GLEAN_MODELS_EIGEN_TYPES_H_
#define GLEAN_MODELS_EIGEN_TYPES_H_

#include <Eigen/Core>

namespace glean::models {

template <typename S>
using MatR = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
template <typename S>
using VecX = Eigen::Matrix<S, Eigen::Dynamic, 1>;
template <typename S>
using RowVecX = Eigen::Matrix<S, 1, Eigen::Dynamic>;

// A raw trajectory: T x D values in the dimensions' own units.
using Trajectory = MatR<double>;

}  // namespace glean::models

#endif  // GLEAN_MODELS_EIGEN_TYPES_H_
