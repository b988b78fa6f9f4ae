// The outside headers most tests include, compiled once per build tree and reused by every
// test target (glean_test): GoogleTest, gRPC's client API, abseil and the standard library are
// most of a test's compile time. Project headers stay out, so a change to one rebuilds only the
// tests that include it. Each test still includes what it uses (a build with
// -DGLEAN_TEST_PCH=OFF checks that).
#ifndef GLEAN_TESTS_TESTING_PRECOMPILED_HEADERS_H_
#define GLEAN_TESTS_TESTING_PRECOMPILED_HEADERS_H_

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "Eigen/Core"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "gmock/gmock.h"
#include "grpcpp/channel.h"
#include "grpcpp/client_context.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "grpcpp/support/status.h"
#include "gtest/gtest.h"

#endif  // GLEAN_TESTS_TESTING_PRECOMPILED_HEADERS_H_
