# Tests of env_server/eval and env_server/render.
add_executable(test_eval stats_test.cpp svg_animation_test.cpp evaluation_test.cpp metric_plot_test.cpp
               line_chart_test.cpp)
target_link_libraries(test_eval PRIVATE srmt_env_eval srmt_render nlohmann_json::nlohmann_json GTest::gtest_main
                      srmt_warnings)
gtest_discover_tests(test_eval PROPERTIES LABELS unit)

add_test(NAME plot_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/plot_cli_test.sh ${CMAKE_BINARY_DIR})
set_tests_properties(plot_cli PROPERTIES LABELS integration TIMEOUT 120)
