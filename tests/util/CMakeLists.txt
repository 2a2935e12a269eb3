add_executable(test_util check_test.cpp compiler_test.cpp json_input_test.cpp rng_test.cpp)
target_link_libraries(test_util PRIVATE srmt_util GTest::gtest_main srmt_warnings)
gtest_discover_tests(test_util PROPERTIES LABELS unit)
