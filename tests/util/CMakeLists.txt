add_executable(test_util check_test.cpp compiler_test.cpp json_input_test.cpp numpy_random_test.cpp
               rng_test.cpp stop_signal_test.cpp)
# Debian's python3-numpy is the oracle of the numpy-exact generator (installed by install-deps).
target_compile_definitions(test_util PRIVATE SRMT_NUMPY_PYTHON="/usr/bin/python3"
    SRMT_NUMPY_STREAMS="${PROJECT_SOURCE_DIR}/tests/tools/numpy_streams.py")
target_link_libraries(test_util PRIVATE srmt_util GTest::gtest_main srmt_warnings)
gtest_discover_tests(test_util PROPERTIES LABELS unit)
