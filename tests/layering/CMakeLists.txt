# The layering rule (README, "Layout"): libraries point down only, actor and learner never link
# each other. Configures this tree afresh (no build) and reads every target's links and every
# library source's includes.
add_test(NAME layering_points_down_only
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.py
                 --source ${PROJECT_SOURCE_DIR} --cmake-arg=-DSRMT_BUILD_TESTS=OFF
                 --cmake-arg=-DSRMT_BUILD_BENCH=OFF)
set_tests_properties(layering_points_down_only PROPERTIES LABELS unit TIMEOUT 300)
