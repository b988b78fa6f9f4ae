// glean-load-bench: a bounded load run against the real glean-server binary on loopback.
// C clients each send N plans back to back; the figures are end-to-end latency percentiles,
// queue time and throughput, with the library planner's time for the same plan, measured in
// this process on one thread, as the baseline. --transports runs the same load once per
// transport (plaintext, TLS, TLS with a bearer token), each on a fresh daemon, in one run.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "base/atomic_file.h"
#include "base/parse_flags.h"
#include "bench/percentile.h"
#include "client/planner_client.h"
#include "models/io/model_file.h"
#include "models/plan.h"
#include "tests/testing/daemon_process.h"

ABSL_FLAG(int, clients, 8, "concurrent clients");
ABSL_FLAG(int, plans, 50, "plans per client");
ABSL_FLAG(int, iterations, 100, "optimiser iterations per plan");
ABSL_FLAG(int, candidates, 60, "candidates per plan");
ABSL_FLAG(std::string, model, "branching_intermediate", "a model of model_repository/");
ABSL_FLAG(std::vector<std::string>, transports, {"plaintext"},
          "comma-separated: plaintext, tls, tls+token; each runs the whole load on its own daemon "
          "(TLS certificates from scripts/make_test_certs.sh)");

namespace {

using glean::bench::Percentile;

constexpr char kBenchToken[] = "load-bench-token-0123456789";

// The daemon flags and client options of one transport; certificates and the token file live in
// `dir`. False for an unknown transport.
bool Transport(const std::string& transport, const std::string& dir,
               std::vector<std::string>* flags, glean::client::ConnectionOptions* options) {
  if (transport == "plaintext") return true;
  if (transport != "tls" && transport != "tls+token") return false;
  flags->push_back("--tls_cert=" + dir + "/certs/server.pem");
  flags->push_back("--tls_key=" + dir + "/certs/server.key");
  options->tls.ca_file = dir + "/certs/ca.pem";
  if (transport == "tls+token") {
    flags->push_back("--auth_token_file=" + dir + "/tokens");
    options->token = kBenchToken;
  }
  return true;
}

}  // namespace

// One straight run, top to bottom: for each transport start the real daemon, load it with the
// clients, print the figures, stop it. Kept in one piece (over 80 lines) so the run reads in the
// order it happens.
int main(int argc, char** argv) {
  glean::ParseFlags(argc, argv, "glean-load-bench", "glean-load-bench [--clients 8] [--plans 50]");
  const std::string name = absl::GetFlag(FLAGS_model);
  const std::string repo = GLEAN_SOURCE_DIR "/model_repository";
  const int clients = absl::GetFlag(FLAGS_clients);
  const int plans = absl::GetFlag(FLAGS_plans);

  absl::StatusOr<glean::models::Model> model =
      glean::models::ReadModelFile(absl::StrCat(repo, "/", name, "/1/model.pb"));
  if (!model.ok()) {
    std::fprintf(stderr, "%s\n", std::string(model.status().message()).c_str());
    return 1;
  }
  const int D = model->spec.codec.raw_dims();
  glean::models::VecX<double> initial(D), goal(D);
  for (int d = 0; d < D; ++d) {
    const auto& dim = model->spec.codec.dim(d);
    initial[d] = dim.min + 0.5 * (dim.max - dim.min);
    goal[d] = dim.min + (d == 0 ? 0.2 : 0.8) * (dim.max - dim.min);
  }
  initial[D - 1] = model->spec.codec.dim(D - 1).min + 0.05;

  glean::models::PlanOptions options = glean::models::DefaultPlanOptions(*model);
  options.iterations = absl::GetFlag(FLAGS_iterations);
  options.candidates = absl::GetFlag(FLAGS_candidates);
  options.threads = 1;
  std::vector<double> library_s;
  for (int i = 0; i < 5; ++i) {
    const absl::Time t0 = absl::Now();
    options.seed = i;
    if (!glean::models::Plan(*model, initial, goal, options).ok()) return 1;
    library_s.push_back(absl::ToDoubleSeconds(absl::Now() - t0));
  }
  const double library_median = Percentile(library_s, 0.5);

  std::string dir_template = "/tmp/glean_load_XXXXXX";
  const std::string dir = ::mkdtemp(dir_template.data());
  const std::string make_certs =
      absl::StrCat("bash " GLEAN_SOURCE_DIR "/scripts/make_test_certs.sh ", dir, "/certs >&2");
  if (std::system(make_certs.c_str()) != 0 ||
      !glean::WriteFileAtomically(dir + "/tokens", absl::StrCat("bench ", kBenchToken, "\n"))
           .ok()) {
    std::fprintf(stderr, "cannot make the certificates and token file in %s\n", dir.c_str());
    return 1;
  }
  int failed = 0;
  for (const std::string& transport : absl::GetFlag(FLAGS_transports)) {
    // The clients share one connection and one token, so they are one caller: no per-caller
    // limit, which with tokens on would otherwise hold them to one plan less than the threads.
    std::vector<std::string> flags = {"--model_repository=" + repo, "--poll_interval=0",
                                      absl::StrCat("--queue_capacity=", clients),
                                      "--max_plans_per_caller=0"};
    glean::client::ConnectionOptions connection;
    if (!Transport(transport, dir, &flags, &connection)) {
      std::fprintf(stderr, "--transports: unknown '%s'; need plaintext, tls or tls+token\n",
                   transport.c_str());
      return 2;
    }
    glean::testing::DaemonProcess daemon(GLEAN_BIN_DIR "/glean-server", flags, dir);
    if (!daemon.ok()) {
      std::fprintf(stderr, "glean-server did not start:\n%s\n", daemon.log().c_str());
      return 1;
    }
    absl::StatusOr<std::unique_ptr<glean::client::Planner>> planner =
        glean::client::Planner::Connect(daemon.address(), connection);
    if (!planner.ok()) return 1;

    std::vector<std::vector<double>> latency(clients), queue(clients);
    std::atomic<int> errors{0};
    const absl::Time start = absl::Now();
    std::vector<std::thread> threads;
    for (int c = 0; c < clients; ++c) {
      threads.emplace_back([&, c] {
        glean::client::PlanRequest r;
        r.model = name;
        r.initial.assign(initial.data(), initial.data() + D);
        r.goal.assign(goal.data(), goal.data() + D);
        r.options.iterations = options.iterations;
        r.options.candidates = options.candidates;
        r.options.progress_interval = options.iterations;
        for (int i = 0; i < plans; ++i) {
          r.options.seed = c * 100000 + i;
          const absl::Time t0 = absl::Now();
          absl::StatusOr<glean::client::PlanResult> result = (*planner)->Plan(r);
          if (!result.ok()) {
            ++errors;
            continue;
          }
          latency[c].push_back(absl::ToDoubleSeconds(absl::Now() - t0));
          queue[c].push_back(result->queue_time_s);
        }
      });
    }
    for (std::thread& t : threads) t.join();
    const double wall_s = absl::ToDoubleSeconds(absl::Now() - start);
    std::vector<double> all_latency, all_queue;
    for (int c = 0; c < clients; ++c) {
      all_latency.insert(all_latency.end(), latency[c].begin(), latency[c].end());
      all_queue.insert(all_queue.end(), queue[c].begin(), queue[c].end());
    }
    if (all_latency.empty()) return 1;
    const double p50 = Percentile(all_latency, 0.5);
    std::printf(
        "load over %s: %d clients x %d plans (%s, %d candidates x %d iterations) on %d planner "
        "threads\n"
        "  plans ok %zu, errors %d, wall %.2f s, %.1f plans/s\n"
        "  latency p50 %.1f ms, p90 %.1f ms, p99 %.1f ms, max %.1f ms\n"
        "  queue   p50 %.1f ms, p99 %.1f ms\n"
        "  library planner, same plan, one thread, this process: %.1f ms (median of 5)\n"
        "  p50 latency / library time: %.2f\n",
        transport.c_str(), clients, plans, name.c_str(), options.candidates, options.iterations,
        static_cast<int>(std::thread::hardware_concurrency()), all_latency.size(), errors.load(),
        wall_s, all_latency.size() / wall_s, p50 * 1e3, Percentile(all_latency, 0.9) * 1e3,
        Percentile(all_latency, 0.99) * 1e3, Percentile(all_latency, 1.0) * 1e3,
        Percentile(all_queue, 0.5) * 1e3, Percentile(all_queue, 0.99) * 1e3, library_median * 1e3,
        p50 / library_median);
    daemon.Signal(SIGTERM);
    daemon.Wait(std::chrono::milliseconds(60000));
    failed += errors.load();
  }
  // Kept after a failure: the daemons' logs are in it.
  if (failed == 0) std::filesystem::remove_all(dir);
  return failed == 0 ? 0 : 1;
}
