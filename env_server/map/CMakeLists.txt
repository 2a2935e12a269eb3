# Maps: grids, parsers, generators, the GraphBLAS graph and cached distance fields.
add_library(srmt_map STATIC
  grid.cpp
  distance.cpp
)
target_include_directories(srmt_map PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_map PUBLIC srmt_util fmt::fmt Threads::Threads PRIVATE srmt_warnings)
