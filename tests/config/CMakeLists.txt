add_executable(test_config config_test.cpp)
target_compile_definitions(test_config PRIVATE
                           SRMT_DEPLOY_CONFIGS="${PROJECT_SOURCE_DIR}/deploy/configs")
target_link_libraries(test_config PRIVATE srmt_config yaml-cpp GTest::gtest_main srmt_warnings)
gtest_discover_tests(test_config PROPERTIES LABELS unit)
