# Drawing episodes (POGEMA-style SVG animations), line charts (evaluation metrics, learning
# curves) and the six-metric radar chart.
add_library(srmt_render STATIC svg_animation.cpp line_chart.cpp learning_curves.cpp metric_plot.cpp
            radar_chart.cpp)
target_include_directories(srmt_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_render PUBLIC srmt_map srmt_env_eval fmt::fmt nlohmann_json::nlohmann_json PRIVATE
                      srmt_warnings)
