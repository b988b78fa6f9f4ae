// What the Planner's calls share: the absl form of a call's deadline, and plan and session ids
// that cannot be guessed.
#ifndef GLEAN_SERVER_CALL_UTIL_H_
#define GLEAN_SERVER_CALL_UTIL_H_

#include <chrono>
#include <random>
#include <string>

#include "absl/strings/str_format.h"
#include "absl/time/time.h"
#include "grpcpp/server_context.h"

namespace glean::server {

// The client's deadline; InfiniteFuture when it set none.
inline absl::Time DeadlineOf(const grpc::CallbackServerContext& context) {
  const auto deadline = context.deadline();
  if (deadline == std::chrono::system_clock::time_point::max()) return absl::InfiniteFuture();
  return absl::FromChrono(deadline);
}

// 128 random bits as 32 hex digits, from the OS's random source: an id that a caller who has
// seen other ids cannot guess.
inline std::string RandomId() {
  std::random_device device;
  return absl::StrFormat("%08x%08x%08x%08x", device(), device(), device(), device());
}

}  // namespace glean::server

#endif  // GLEAN_SERVER_CALL_UTIL_H_
