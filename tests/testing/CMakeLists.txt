# The helpers every test shares (and the benches that start daemons): temporary directories,
# daemons and the glean binary as child processes, status matchers, metric scraping, the shipped
# models, a tiny sweep and the glean-server fixture of the server_*_test targets. Header-only;
# glean_test links it into every test, and a test using a helper that needs more (the models, the
# gRPC services) links that itself.
glean_library(test_support PUBLIC glean::base absl::status absl::strings)
