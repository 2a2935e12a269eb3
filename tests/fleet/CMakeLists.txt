# The fleet: chunk validation, chunk <-> message and episode samples (unit); srmt_learner and
# srmt_actor as real processes over loopback with a hostile publisher (integration).
add_executable(test_fleet_unit fleet_unit_test.cpp)
target_link_libraries(test_fleet_unit PRIVATE srmt_learner_dds srmt_actor_dds GTest::gtest_main
                      srmt_warnings)
gtest_discover_tests(test_fleet_unit PROPERTIES LABELS unit)

add_executable(fleet_injector fleet_injector.cpp)
target_link_libraries(fleet_injector PRIVATE srmt_transport srmt_rollout_messages CLI11::CLI11 fmt::fmt srmt_warnings)

# srmt_learner with its trajectory reader made deaf (a fault no flag of the product has).
add_executable(fleet_deaf_learner deaf_learner.cpp)
target_link_libraries(fleet_deaf_learner PRIVATE srmt_learner_command spdlog::spdlog srmt_warnings)

find_program(SRMT_FASTDDS_TOOL fastdds)
add_executable(test_fleet fleet_test.cpp)
target_link_libraries(test_fleet PRIVATE srmt_policy_eval srmt_actor_core srmt_model_core srmt_env_eval
                      srmt_test_child_process nlohmann_json::nlohmann_json GTest::gtest_main
                      srmt_warnings)
add_dependencies(test_fleet srmt_learner srmt_actor fleet_injector fleet_deaf_learner)
target_compile_definitions(test_fleet PRIVATE
  SRMT_LEARNER_BIN="$<TARGET_FILE:srmt_learner>"
  SRMT_ACTOR_BIN="$<TARGET_FILE:srmt_actor>"
  SRMT_INJECTOR_BIN="$<TARGET_FILE:fleet_injector>"
  SRMT_DEAF_LEARNER_BIN="$<TARGET_FILE:fleet_deaf_learner>"
  SRMT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/deploy/configs"
  SRMT_DDS_PROFILES_DIR="${SRMT_DDS_PROFILES_DIR}"
  $<$<BOOL:${SRMT_FASTDDS_TOOL}>:SRMT_FASTDDS_TOOL="${SRMT_FASTDDS_TOOL}">)
# One domain per test process; each test under ~2 minutes on 2 cores.
gtest_discover_tests(test_fleet PROPERTIES LABELS integration TIMEOUT 400
                     RUN_SERIAL TRUE DISCOVERY_TIMEOUT 60)

add_executable(test_weights_source weights_source_test.cpp)
target_link_libraries(test_weights_source PRIVATE srmt_actor_dds srmt_model_core GTest::gtest_main
                      srmt_warnings)
target_compile_definitions(test_weights_source PRIVATE
  SRMT_DDS_PROFILES_DIR="${SRMT_DDS_PROFILES_DIR}")
gtest_discover_tests(test_weights_source PROPERTIES LABELS integration TIMEOUT 120)

# The seam's contract, one suite for every implementation: in-process, DDS CDR (local.xml),
# DDS zero-copy (local-zero-copy.xml). A test program, so it links both halves.
add_executable(test_seam_conformance seam_conformance_test.cpp)
target_link_libraries(test_seam_conformance PRIVATE srmt_actor_dds srmt_learner_dds srmt_rollout
                      srmt_model_core GTest::gtest_main srmt_warnings)
target_compile_definitions(test_seam_conformance PRIVATE
  SRMT_DDS_PROFILES_DIR="${SRMT_DDS_PROFILES_DIR}" SRMT_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
gtest_discover_tests(test_seam_conformance PROPERTIES LABELS integration TIMEOUT 180)
