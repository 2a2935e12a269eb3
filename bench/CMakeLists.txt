# Google Benchmark executables; each states what it compares in its heading comment.
find_package(benchmark REQUIRED)

add_executable(bench_map_bfs bench_map_bfs.cpp)
target_compile_definitions(bench_map_bfs PRIVATE SRMT_DATA_DIR="${SRMT_DATA_DIR}")
target_link_libraries(bench_map_bfs PRIVATE srmt_map benchmark::benchmark srmt_warnings)
