# Google Benchmark programs (configure with -DVCPFLIGHT_BUILD_BENCHMARKS=ON; benchmarks/run
# builds them in Release into build/bench and runs them). Not part of scripts/test.sh.
find_package(benchmark REQUIRED)

string(TOUPPER "${CMAKE_BUILD_TYPE}" _vcpflight_bench_config)
set(_vcpflight_bench_flags "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_vcpflight_bench_config}}")
string(STRIP "${_vcpflight_bench_flags}" _vcpflight_bench_flags)

# vcpflight_add_benchmark(<name> <sources>...): one benchmark program with the shared main
# (bench_main.cpp). benchmarks/run runs every program called vcpflight_bench_* that it finds,
# so a new program needs only this line.
function(vcpflight_add_benchmark name)
  add_executable(${name} bench_main.cpp ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests/cpp)
  target_link_libraries(${name} PRIVATE vcpflight::vcpflight benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE
    VCPFLIGHT_BENCH_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
    VCPFLIGHT_BENCH_FLAGS="${_vcpflight_bench_flags}"
    VCPFLIGHT_BENCH_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
  vcpflight_project_target(${name})
endfunction()

vcpflight_add_benchmark(vcpflight_bench_controller bench_controller.cpp)
vcpflight_add_benchmark(vcpflight_bench_simulator bench_simulator.cpp)
vcpflight_add_benchmark(vcpflight_bench_flapping bench_flapping.cpp)
vcpflight_add_benchmark(vcpflight_bench_integrators bench_integrators.cpp)
