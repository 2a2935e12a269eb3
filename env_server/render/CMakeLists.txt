# Drawing episodes (POGEMA-style SVG animations).
add_library(srmt_render STATIC svg_animation.cpp)
target_include_directories(srmt_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_render PUBLIC srmt_map fmt::fmt PRIVATE srmt_warnings)
