# Micro-benchmarks (Google Benchmark), built with -DIMMERSE_BENCH=ON:
#   immerse_bench_split    the split kernel, children per second
#   immerse_bench_queries  crossing test, winding number, distance: queries per second
#   immerse_bench_remesh   a new body position in a session that keeps the background
#   immerse_bench_memory   the host's price of fresh pages: first touch against rewrite, bytes per second
# The end-to-end suite is bench/run_suite.sh; it runs these too when built.
find_package(benchmark REQUIRED)

foreach(b split queries remesh memory)
  add_executable(immerse_bench_${b} micro/${b}.cpp micro/main.cpp ${PROJECT_SOURCE_DIR}/src/app/malloc_tuning.cpp)
  target_link_libraries(immerse_bench_${b} PRIVATE immerse_core benchmark::benchmark)
  target_compile_definitions(immerse_bench_${b} PRIVATE IMMERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_options(immerse_bench_${b} PRIVATE -Wall -Wextra)
endforeach()
