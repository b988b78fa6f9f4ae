# The helpers every test shares (and the benches that start daemons): temporary directories,
# daemons and the glean binary as child processes, status matchers, metric scraping, the shipped
# models, a tiny sweep and the glean-server fixture of the server_*_test targets. Header-only;
# glean_test links it into every test, and a test using a helper that needs more (the models, the
# gRPC services) links that itself.
glean_library(test_support PUBLIC glean::base absl::status absl::strings)

# The precompiled headers every test reuses (precompiled_headers.h): built by this target with
# the flags and definitions glean_test gives each test, since a precompiled header only serves
# translation units compiled like it.
if(GLEAN_BUILD_TESTS AND GLEAN_TEST_PCH)
  add_library(glean_test_pch STATIC precompiled_headers.cc)
  target_link_libraries(glean_test_pch PRIVATE glean::test_support glean::warnings glean::native
                        GTest::gmock GTest::gtest_main gRPC::grpc++ Eigen3::Eigen
                        absl::synchronization)
  glean_test_definitions(glean_test_pch)
  target_precompile_headers(glean_test_pch PRIVATE
                            ${CMAKE_CURRENT_SOURCE_DIR}/precompiled_headers.h)
endif()
