// main() of every vcpflight benchmark program: Google Benchmark's own, plus the build in the
// JSON context (compiler, flags, build type, vcpflight version), so a result file says what
// produced it.
#include <benchmark/benchmark.h>

#include "vcpflight/version.hpp"

int main(int argc, char** argv) {
  benchmark::AddCustomContext("vcpflight_version", VCPFLIGHT_VERSION_STRING);
  benchmark::AddCustomContext("compiler", VCPFLIGHT_BENCH_COMPILER);
  benchmark::AddCustomContext("compiler_flags", VCPFLIGHT_BENCH_FLAGS);
  benchmark::AddCustomContext("build_type", VCPFLIGHT_BENCH_BUILD_TYPE);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
