add_executable(test_srmt model_test.cpp checkpoint_test.cpp)
target_link_libraries(test_srmt PRIVATE srmt_model GTest::gtest_main srmt_warnings)
gtest_discover_tests(test_srmt PROPERTIES LABELS unit)
