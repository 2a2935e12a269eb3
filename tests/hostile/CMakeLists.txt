# Careless and hostile input to the commands (issue "hostile input"): bad flags and values.
add_test(NAME hostile_bad_flags
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bad_flags.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(hostile_bad_flags PROPERTIES LABELS unit TIMEOUT 180)

# Seeded mutation fuzzing of every input format, a few seconds each (longer: run srmt_fuzz by
# hand, or under the asan preset: cmake --preset asan && cmake --build --preset asan --target
# srmt_fuzz && ctest --preset asan -L fuzz).
add_executable(srmt_fuzz fuzz_inputs.cpp)
target_link_libraries(srmt_fuzz PRIVATE srmt_learner_dds srmt_actor_dds srmt_transport srmt_idl
                      srmt_config srmt_model_core srmt_env_cli CLI11::CLI11 fmt::fmt srmt_warnings)
set(SRMT_FUZZ_SECONDS 3 CACHE STRING "seconds per format in the fuzz tests")
set(A ${PROJECT_SOURCE_DIR}/tests/assets)
set(srmt_fuzz_cases
    "safetensors"
    "scenario|${A}/replay/issue1_block_both.json|${A}/replay/lifelong_goal_sequence.json|${A}/replay/custom_positions_num_agents.json"
    "config|${PROJECT_SOURCE_DIR}/deploy/configs/bottleneck-base.yaml|${PROJECT_SOURCE_DIR}/deploy/configs/lifelong-mazes.yaml|${A}/config/aliases.yaml"
    "benchmark|--maps|${A}/env_map/mini-maps.yaml|${A}/env_map/mini-lmapf.yaml|${A}/env_map/mini-mapf.yaml"
    "maps|${A}/env_map/mini-maps.yaml"
    "movingai|${A}/env_map/tiny.map"
    "chunk")
foreach(case ${srmt_fuzz_cases})
  string(REPLACE "|" ";" args "${case}")
  list(GET args 0 format)
  add_test(NAME fuzz_${format}
           COMMAND srmt_fuzz ${args} --seconds ${SRMT_FUZZ_SECONDS}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(fuzz_${format} PROPERTIES LABELS "unit;fuzz" TIMEOUT 120)
endforeach()

# Disk full mid-run (root: a tmpfs in a private mount namespace): non-zero exit, the last good
# checkpoint kept and resumable.
add_test(NAME hostile_disk_full
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/disk_full.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(hostile_disk_full PROPERTIES LABELS integration TIMEOUT 300)

# A small /dev/shm (root: a tmpfs in a private mount namespace): UDP or the CDR path, said
# once, both processes exit 0, no SIGBUS.
add_test(NAME hostile_small_shm
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/small_shm.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(hostile_small_shm PROPERTIES LABELS integration TIMEOUT 300)

# Stale and damaged Fast DDS files in /dev/shm (root: a tmpfs in a private mount namespace):
# damaged port files and mutexes, segments of SIGKILLed processes; both processes exit 0, the
# leftovers removed with a message, SIGTERM ends a learner within a second.
add_test(NAME hostile_stale_shm
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/stale_shm.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(hostile_stale_shm PROPERTIES LABELS integration TIMEOUT 300)
