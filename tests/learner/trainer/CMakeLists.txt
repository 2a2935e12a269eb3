# The PPO learner over chunks (unit) and a short Bottleneck training run that must learn
# (learning: fixed seeds, a few minutes on 2 cores, CSR >= 0.9 on an evaluation).
add_executable(test_trainer ppo_learner_test.cpp)
target_link_libraries(test_trainer PRIVATE srmt_trainer srmt_actor_core GTest::gtest_main srmt_warnings)
gtest_discover_tests(test_trainer PROPERTIES LABELS unit)

add_executable(test_learning bottleneck_learning_test.cpp)
target_compile_definitions(test_learning PRIVATE
                           SRMT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/deploy/configs")
target_link_libraries(test_learning PRIVATE srmt_trainer srmt_actor_core srmt_env_eval GTest::gtest_main
                      srmt_warnings)
gtest_discover_tests(test_learning TEST_FILTER "-Bf16Learning.*:SeedsLearning.*" PROPERTIES
                     LABELS learning TIMEOUT 900 DISCOVERY_TIMEOUT 60)
# The default run on 10 seeds, 9 must solve (about 8 minutes on 2 cores): label slow.
add_test(NAME SeedsLearning.DefaultRunSolvesNineOfTenSeeds
         COMMAND test_learning --gtest_filter=SeedsLearning.*)
set_tests_properties(SeedsLearning.DefaultRunSolvesNineOfTenSeeds
                     PROPERTIES LABELS "learning;slow" TIMEOUT 1800)
# bf16 against fp32 on 10 seeds each (about 16 minutes on 2 cores): label slow.
add_test(NAME Bf16Learning.BottleneckLearnsAsWellAsFp32
         COMMAND test_learning --gtest_filter=Bf16Learning.*)
set_tests_properties(Bf16Learning.BottleneckLearnsAsWellAsFp32
                     PROPERTIES LABELS "learning;slow" TIMEOUT 1800)

# Lifelong MAPF: behaviour cloning of PIBT, then PPO, must beat shortest-path on held-out seeds.
add_executable(test_lmapf_learning lmapf_learning_test.cpp)
target_compile_definitions(test_lmapf_learning PRIVATE
                           SRMT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/deploy/configs")
target_link_libraries(test_lmapf_learning PRIVATE srmt_trainer srmt_actor_core srmt_env_eval GTest::gtest_main
                      srmt_warnings)
gtest_discover_tests(test_lmapf_learning TEST_FILTER "-Bf16Learning.*" PROPERTIES
                     LABELS learning TIMEOUT 900 DISCOVERY_TIMEOUT 60)
# bf16 against fp32, the same seeds (about 3.5 minutes on 2 cores): label slow.
add_test(NAME Bf16Learning.LmapfLearnsAsWellAsFp32
         COMMAND test_lmapf_learning --gtest_filter=Bf16Learning.*)
set_tests_properties(Bf16Learning.LmapfLearnsAsWellAsFp32
                     PROPERTIES LABELS "learning;slow" TIMEOUT 1800)

# Behaviour cloning's mechanics (plain and DAgger), a few seconds.
add_executable(test_behaviour_cloning behaviour_cloning_test.cpp)
target_compile_definitions(test_behaviour_cloning PRIVATE
                           SRMT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/deploy/configs")
target_link_libraries(test_behaviour_cloning PRIVATE srmt_trainer GTest::gtest_main srmt_warnings)
gtest_discover_tests(test_behaviour_cloning PROPERTIES LABELS unit TIMEOUT 120
                     DISCOVERY_TIMEOUT 60)

# srmt_train's run folder, --resume keeping the run's flags, and the ETA under --max-seconds.
add_test(NAME train_cli_run_folder
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/train_cli_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(train_cli_run_folder PROPERTIES LABELS integration TIMEOUT 300)

# The data-parallel learner over in-process ranks: bitwise the one-process learner.
add_executable(test_data_parallel data_parallel_test.cpp)
target_link_libraries(test_data_parallel PRIVATE srmt_trainer srmt_actor_core GTest::gtest_main srmt_warnings)
gtest_discover_tests(test_data_parallel PROPERTIES LABELS unit)
