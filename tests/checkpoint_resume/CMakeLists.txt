# Training checkpoints and exact resume: actor and learner state round trips, the checkpoint
# folder (atomic, verified, pruned), and resumed runs that match uninterrupted ones bitwise.
add_executable(test_checkpoint_resume actor_state_test.cpp learner_state_test.cpp
               determinism_test.cpp)
target_link_libraries(test_checkpoint_resume PRIVATE srmt_trainer srmt_actor_core GTest::gtest_main srmt_warnings)
gtest_discover_tests(test_checkpoint_resume PROPERTIES LABELS unit)

add_executable(test_resume resume_test.cpp)
target_compile_definitions(test_resume PRIVATE SRMT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/deploy/configs")
target_link_libraries(test_resume PRIVATE srmt_trainer srmt_actor_core GTest::gtest_main srmt_warnings)
gtest_discover_tests(test_resume PROPERTIES LABELS integration TIMEOUT 300)
