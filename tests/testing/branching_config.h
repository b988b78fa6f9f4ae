// A training config for the paper's 2D network, for tests. Each test appends the fields it varies
// (epochs, seed, train_data, intervals).
#ifndef GLEAN_TESTS_TESTING_BRANCHING_CONFIG_H_
#define GLEAN_TESTS_TESTING_BRANCHING_CONFIG_H_

namespace glean::testing {

inline constexpr char kBranchingConfigHead[] =
    "name: \"tiny\"\n"
    "architecture {\n"
    "  layers { neurons: 20 z_units: 2 tau: 4 meta_prior: 0.01 }\n"
    "  layers { neurons: 10 z_units: 1 tau: 8 meta_prior: 0.005 }\n"
    "  w_init: 0.01\n"
    "  timesteps: 30\n"
    "  dims { name: \"x\" min: 0 max: 1 sigma: 0.005 bins: 10 }\n"
    "  dims { name: \"y\" min: 0 max: 1 sigma: 0.005 bins: 10 }\n"
    "}\n"
    "learning_rate: 0.001\n"
    "dropout: 0.5\n";

}  // namespace glean::testing

#endif  // GLEAN_TESTS_TESTING_BRANCHING_CONFIG_H_
