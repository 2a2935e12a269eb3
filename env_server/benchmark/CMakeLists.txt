# The POGEMA benchmark's LMAPF suite: published per-instance results, the six high-level
# metrics, the suite runner with its tables and radar chart.
add_library(srmt_benchmark STATIC results.cpp six_metrics.cpp lmapf_suite.cpp)
target_include_directories(srmt_benchmark PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_benchmark PUBLIC srmt_env_eval srmt_render nlohmann_json::nlohmann_json
  fmt::fmt PRIVATE srmt_warnings)
