#include "rpc/stop_signals.h"

#include <pthread.h>
#include <unistd.h>

#include <cstdlib>
#include <thread>

#include "gtest/gtest.h"

namespace glean::rpc {
namespace {

// Each case runs in a fresh process (threadsafe death tests re-run the binary for the one case),
// so no thread exists that was started before the signals were blocked. alarm() bounds it.

// SIGHUP twice, then SIGTERM, all sent to the process from a thread started after StopSignals.
[[noreturn]] void ReloadTwiceThenStop() {
  alarm(20);
  int reloads = 0;
  StopSignals signals([&reloads] {
    ++reloads;
    kill(getpid(), reloads < 2 ? SIGHUP : SIGTERM);
  });
  std::thread sender([] { kill(getpid(), SIGHUP); });
  const int signal = signals.Wait();
  sender.join();
  std::exit(signal == SIGTERM && reloads == 2 ? 0 : 10 + reloads);
}

// SIGINT stops; without a reload SIGHUP is left to its default action (not blocked).
[[noreturn]] void InterruptWithoutReload() {
  alarm(20);
  StopSignals signals;
  sigset_t blocked;
  pthread_sigmask(SIG_BLOCK, nullptr, &blocked);
  if (sigismember(&blocked, SIGHUP)) std::exit(3);
  if (!sigismember(&blocked, SIGTERM) || !sigismember(&blocked, SIGINT)) std::exit(4);
  std::thread sender([] { kill(getpid(), SIGINT); });
  const int signal = signals.Wait();
  sender.join();
  std::exit(signal == SIGINT ? 0 : 5);
}

TEST(StopSignalsDeathTest, HangUpReloadsAndTerminateStops) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(ReloadTwiceThenStop(), ::testing::ExitedWithCode(0), "");
}

TEST(StopSignalsDeathTest, InterruptStopsAndHangUpIsNotTaken) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(InterruptWithoutReload(), ::testing::ExitedWithCode(0), "");
}

TEST(StopSignalsTest, NamesTheSignals) {
  EXPECT_STREQ(StopSignals::Name(SIGTERM), "SIGTERM");
  EXPECT_STREQ(StopSignals::Name(SIGINT), "SIGINT");
  EXPECT_STREQ(StopSignals::Name(SIGHUP), "SIGHUP");
}

}  // namespace
}  // namespace glean::rpc
