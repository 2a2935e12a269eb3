# Transport integration tests: real processes (transport_peer) over loopback, one DDS domain
# per test process.
add_executable(transport_peer transport_peer.cpp)
# srmt_idl and srmt_checkpoint: the block injector writes raw zero-copy weights blocks.
target_link_libraries(transport_peer PRIVATE srmt_transport srmt_rollout_messages srmt_idl srmt_checkpoint CLI11::CLI11
                      fmt::fmt srmt_warnings)
add_library(srmt_test_child_process STATIC child_process.cpp)
target_include_directories(srmt_test_child_process PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_test_child_process PRIVATE srmt_warnings)

find_program(SRMT_FASTDDS_TOOL fastdds)
find_program(SRMT_DISCOVERY_SERVER fast-discovery-server)
add_executable(test_transport transport_test.cpp)
target_link_libraries(test_transport PRIVATE srmt_transport srmt_test_child_process
                      GTest::gtest_main srmt_warnings)
add_dependencies(test_transport transport_peer)
target_compile_definitions(test_transport PRIVATE
  SRMT_TRANSPORT_PEER="$<TARGET_FILE:transport_peer>"
  SRMT_DDS_PROFILES_DIR="${SRMT_DDS_PROFILES_DIR}"
  SRMT_TRANSPORT_TEST_PROFILES="${CMAKE_CURRENT_SOURCE_DIR}/test_profiles.xml"
  $<$<BOOL:${SRMT_FASTDDS_TOOL}>:SRMT_FASTDDS_TOOL="${SRMT_FASTDDS_TOOL}">
  $<$<BOOL:${SRMT_DISCOVERY_SERVER}>:SRMT_DISCOVERY_SERVER="${SRMT_DISCOVERY_SERVER}">)
set(SRMT_TRANSPORT_TEST_ENV "")
if(SRMT_SANITIZE STREQUAL "thread")
  set(SRMT_TRANSPORT_TEST_ENV
      "TSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/tsan_fastdds.supp")
endif()
gtest_discover_tests(test_transport TEST_FILTER "TransportTest.*:TrajectoryTest.*"
                     PROPERTIES LABELS integration TIMEOUT 60
                     ENVIRONMENT "${SRMT_TRANSPORT_TEST_ENV}")
gtest_discover_tests(test_transport TEST_FILTER "TransportProfiles.*"
                     PROPERTIES LABELS unit TIMEOUT 60
                     ENVIRONMENT "${SRMT_TRANSPORT_TEST_ENV}")
# /dev/shm files: RUN_SERIAL, another test's live pools must not look stale to it.
gtest_discover_tests(test_transport TEST_FILTER "TransportFiles.*"
                     PROPERTIES LABELS unit TIMEOUT 60 RUN_SERIAL TRUE
                     ENVIRONMENT "${SRMT_TRANSPORT_TEST_ENV}")

# The zero-copy chunk encoding, in process.
add_executable(test_chunk_encoding chunk_encoding_test.cpp)
target_link_libraries(test_chunk_encoding PRIVATE srmt_transport srmt_rollout_messages GTest::gtest_main srmt_warnings)
gtest_discover_tests(test_chunk_encoding PROPERTIES LABELS unit TIMEOUT 60)
