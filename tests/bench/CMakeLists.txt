# Google Benchmark programs: every bench_*.cpp here joins the dener_bench binary. Benchmarks
# measure; they are never pass/fail tests. Run: build/default/tests/bench/dener_bench
find_package(benchmark REQUIRED)
file(GLOB DENER_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
add_executable(dener_bench ${DENER_BENCH_SOURCES})
target_link_libraries(dener_bench PRIVATE dener_core dener benchmark::benchmark_main)
dener_warnings(dener_bench)
