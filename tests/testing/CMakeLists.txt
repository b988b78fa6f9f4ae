# The helpers every test shares (and the benches that start daemons): temporary directories,
# daemons and the glean binary as child processes, status matchers, metric scraping, the shipped
# models and a tiny sweep. Header-only; glean_test links it into every test.
glean_library(test_support PUBLIC glean::base absl::status absl::strings)
