# Benchmarks (Google Benchmark) and the accuracy-versus-time harness.
find_package(benchmark REQUIRED)
add_executable(render_bench render_bench.cpp)
target_link_libraries(render_bench PRIVATE vista_session benchmark::benchmark vista_warnings)
add_executable(dvr_step_accuracy dvr_step_accuracy.cpp)
target_link_libraries(dvr_step_accuracy PRIVATE vista_session vista_warnings)
