# The experiment config: plain structs, YAML loading with includes and overrides, validation.
add_library(srmt_config STATIC config.cpp loader.cpp)
target_include_directories(srmt_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_config PUBLIC fmt::fmt PRIVATE yaml-cpp srmt_warnings)
