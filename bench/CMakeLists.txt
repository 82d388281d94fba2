# Benchmarks (Google Benchmark), the accuracy-against-time harness and the VTK comparison.
find_package(benchmark REQUIRED)
add_library(vista_bench_support STATIC bench_support.cpp)
target_link_libraries(vista_bench_support PUBLIC vista_session PRIVATE vista_warnings)
target_compile_definitions(vista_bench_support PUBLIC VISTA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(render_bench render_bench.cpp)
target_link_libraries(render_bench PRIVATE vista_bench_support benchmark::benchmark vista_warnings)
add_executable(accuracy_knobs accuracy_knobs.cpp)
target_link_libraries(accuracy_knobs PRIVATE vista_bench_support vista_warnings)
add_executable(vtk_comparison vtk_comparison.cpp)
target_link_libraries(vtk_comparison PRIVATE vista_bench_support vista_io vista_warnings)
