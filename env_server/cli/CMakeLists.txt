# The srmt_env command: a library of subcommands and a thin main.
add_library(srmt_env_cli STATIC
  scenario.cpp
  replay.cpp
  bench_command.cpp
  eval_command.cpp
  lmapf_command.cpp
)
target_include_directories(srmt_env_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(srmt_env_cli PRIVATE SRMT_DATA_DIR="${SRMT_DATA_DIR}")
target_link_libraries(srmt_env_cli PUBLIC srmt_env_core srmt_env_eval srmt_render srmt_benchmark CLI11::CLI11
  nlohmann_json::nlohmann_json PRIVATE srmt_warnings)

add_executable(srmt_env main.cpp)
target_link_libraries(srmt_env PRIVATE srmt_env_cli srmt_warnings)

# srmt_plot: runs (learning curves) or evaluation tables overlaid, with a legend.
add_executable(srmt_plot plot_main.cpp)
target_link_libraries(srmt_plot PRIVATE srmt_env_eval srmt_render srmt_checkpoint CLI11::CLI11
                      nlohmann_json::nlohmann_json srmt_warnings)
