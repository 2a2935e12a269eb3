# The experiment config: plain structs, YAML loading with includes and overrides, validation,
# and what every process resolves from it (model, chunk shape, worker seeds).
add_library(srmt_config STATIC config.cpp loader.cpp resolve.cpp)
target_include_directories(srmt_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_config PUBLIC srmt_model_core srmt_rollout fmt::fmt PRIVATE yaml-cpp srmt_warnings)
