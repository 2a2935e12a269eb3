add_executable(test_nn layers_test.cpp safetensors_test.cpp)
target_link_libraries(test_nn PRIVATE srmt_nn srmt_safetensors GTest::gtest_main srmt_warnings)
gtest_discover_tests(test_nn PROPERTIES LABELS unit)
