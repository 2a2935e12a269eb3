# srmt_monitor: the fleet view and curve plots, the dashboard's server (unit); a real learner +
# actor + monitor over loopback, the actor SIGKILLed and shown dead within 2 s, and the
# dashboard opened in headless Chromium (integration).
add_executable(test_monitor_unit monitor_unit_test.cpp)
target_link_libraries(test_monitor_unit PRIVATE srmt_monitor_view GTest::gtest_main srmt_warnings)
gtest_discover_tests(test_monitor_unit PROPERTIES LABELS unit)
add_executable(test_dashboard dashboard_test.cpp)
target_link_libraries(test_dashboard PRIVATE srmt_monitor_dashboard PkgConfig::HTTPLIB
                      GTest::gtest_main srmt_warnings)
gtest_discover_tests(test_dashboard PROPERTIES LABELS unit)

find_program(SRMT_FASTDDS_TOOL fastdds)
find_program(SRMT_CHROMIUM NAMES chromium chromium-browser)
find_program(SRMT_CHROMEDRIVER chromedriver)
# srmt_monitor_fleet_test(NAME SOURCE [LIBS...]): a test over a loopback fleet
# (fleet_fixture.hpp): the programs it starts and where their configs and profiles are.
function(srmt_monitor_fleet_test name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE srmt_test_child_process nlohmann_json::nlohmann_json
                        GTest::gtest_main srmt_warnings ${ARGN})
  add_dependencies(${name} srmt_learner srmt_actor srmt_monitor)
  target_compile_definitions(${name} PRIVATE
    SRMT_LEARNER_BIN="$<TARGET_FILE:srmt_learner>"
    SRMT_ACTOR_BIN="$<TARGET_FILE:srmt_actor>"
    SRMT_MONITOR_BIN="$<TARGET_FILE:srmt_monitor>"
    SRMT_CHROMIUM="$<$<BOOL:${SRMT_CHROMIUM}>:${SRMT_CHROMIUM}>"
    SRMT_CHROMEDRIVER="$<$<BOOL:${SRMT_CHROMEDRIVER}>:${SRMT_CHROMEDRIVER}>"
    SRMT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/deploy/configs"
    SRMT_DDS_PROFILES_DIR="${SRMT_DDS_PROFILES_DIR}"
    $<$<BOOL:${SRMT_FASTDDS_TOOL}>:SRMT_FASTDDS_TOOL="${SRMT_FASTDDS_TOOL}">)
  gtest_discover_tests(${name} PROPERTIES LABELS integration TIMEOUT 300
                       RUN_SERIAL TRUE DISCOVERY_TIMEOUT 60)
endfunction()
srmt_monitor_fleet_test(test_monitor monitor_test.cpp)
# The dashboard in a real headless browser (Debian's chromium, driven by chromium-driver).
srmt_monitor_fleet_test(test_dashboard_browser dashboard_browser_test.cpp PkgConfig::HTTPLIB)
