add_executable(test_model model_test.cpp checkpoint_test.cpp agent_memory_test.cpp
               action_sampling_test.cpp)
target_link_libraries(test_model PRIVATE srmt_model_core GTest::gtest_main srmt_warnings)
gtest_discover_tests(test_model PROPERTIES LABELS unit)

# PyTorch reference: Debian's python3-torch (installed by tests/run.sh); fails if it is missing.
add_test(NAME srmt_torch_reference
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/reference_test.py
                 --srmt-model $<TARGET_FILE:srmt_model>)
set_tests_properties(srmt_torch_reference PROPERTIES LABELS reference TIMEOUT 900)

# The command refuses a missing checkpoint with a message naming it.
add_test(NAME srmt_model_refuses_missing_weights
         COMMAND srmt_model forward --weights /nonexistent/w.safetensors --inputs x --out y)
set_tests_properties(srmt_model_refuses_missing_weights PROPERTIES LABELS unit
                     PASS_REGULAR_EXPRESSION "cannot open safetensors file '/nonexistent/w.safetensors'")
