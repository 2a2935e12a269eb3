# Maps: grids, parsers, generators, the GraphBLAS graph and cached distance fields.
add_library(srmt_map STATIC
  grid.cpp
  distance.cpp
  penalty_map.cpp
  text_file.cpp
  movingai.cpp
  yaml_doc.cpp
  map_registry.cpp
  benchmark_set.cpp
  random_map.cpp
  maze.cpp
  warehouse.cpp
  bottleneck.cpp
  puzzle.cpp
  components.cpp
  graphblas.cpp
  map_graph.cpp
  task_check.cpp
)
target_include_directories(srmt_map PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_map PUBLIC srmt_util fmt::fmt Threads::Threads GraphBLAS::GraphBLAS
  PRIVATE yaml-cpp srmt_warnings)
# Generated maps must be identical on every host; with -march=native the compiler could fuse
# a*b+c into FMAs where the CPU has them and round differently, so contraction stays off.
target_compile_options(srmt_map PRIVATE -ffp-contract=off)
