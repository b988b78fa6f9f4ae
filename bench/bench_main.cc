// glean-bench's main: Google Benchmark's, with --version as every glean binary has it.
#include <cstdio>
#include <cstring>

#include "base/version.h"
#include "benchmark/benchmark.h"

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--version") == 0) {
      std::printf("%s\n", glean::VersionLine("glean-bench").c_str());
      return 0;
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
