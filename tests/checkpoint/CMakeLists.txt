add_executable(test_checkpoint crc32c_test.cpp atomic_file_test.cpp checksummed_file_test.cpp
               manifest_test.cpp run_lock_test.cpp run_folder_layout_test.cpp)
target_link_libraries(test_checkpoint PRIVATE srmt_checkpoint GTest::gtest_main srmt_warnings)
gtest_discover_tests(test_checkpoint PROPERTIES LABELS unit)
