// A client that opens a Control session on glean-server and then waits to be killed, for tests
// of a client that disappears: control_test_client ADDRESS MODEL X0,Y0 GX,GY. Prints "open" once
// the first step has arrived; exits by itself after 120 s.
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "client/control_session.h"
#include "client/planner_client.h"

namespace {

std::vector<double> Values(const char* text) {
  std::vector<double> out;
  for (absl::string_view part : absl::StrSplit(text, ',')) {
    double v = 0;
    if (absl::SimpleAtod(part, &v)) out.push_back(v);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: control_test_client ADDRESS MODEL FIRST_FRAME GOAL\n");
    return 2;
  }
  absl::StatusOr<std::unique_ptr<glean::client::Planner>> planner =
      glean::client::Planner::Connect(argv[1]);
  if (!planner.ok()) return 1;
  glean::client::ControlSettings settings;
  settings.model = argv[2];
  settings.first_frame = Values(argv[3]);
  settings.goal = Values(argv[4]);
  settings.options.iterations = 50;
  settings.options.candidates = 8;
  absl::StatusOr<std::unique_ptr<glean::client::ControlSession>> session =
      (*planner)->StartControl(settings);
  if (!session.ok()) {
    std::fprintf(stderr, "%s\n", std::string(session.status().message()).c_str());
    return 1;
  }
  std::printf("open\n");
  std::fflush(stdout);
  std::this_thread::sleep_for(std::chrono::seconds(120));
  return 0;
}
