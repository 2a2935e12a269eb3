# The layering rule (README, "Layout"): libraries point down only, actor and learner never link
# each other. Configures this tree afresh (no build) and reads every target's links and every
# library source's includes.
add_test(NAME layering_points_down_only
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.py
                 --source ${PROJECT_SOURCE_DIR} --cmake-arg=-DSRMT_BUILD_TESTS=OFF
                 --cmake-arg=-DSRMT_BUILD_BENCH=OFF)
set_tests_properties(layering_points_down_only PROPERTIES LABELS unit TIMEOUT 300)

# The checker itself: a tree with a learner library named *_cli in a cli/ folder that links and
# includes the actor (what the old exemption for command libraries let through), and with
# common/rollout and common/transport including each other (as they once did), is refused.
add_test(NAME layering_refuses_a_sideways_cli_library
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.py
                 --source ${CMAKE_CURRENT_SOURCE_DIR}/sideways_tree)
set_tests_properties(layering_refuses_a_sideways_cli_library PROPERTIES LABELS unit TIMEOUT 120
  PASS_REGULAR_EXPRESSION "target srmt_train_cli [(]learner, learner/trainer/cli[)] links srmt_actor_core.*include circle: common/rollout <-> common/transport.*1 links and 1 includes against the layers, 1 include circles")

# No function of the product code (common, env_server, actor, learner) is longer than 120
# lines (docs/house.md lists the longest), and the check itself finds one that is.
add_test(NAME functions_at_most_120_lines
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/function_lengths.py
                 ${PROJECT_SOURCE_DIR} 10 --max 120)
set_tests_properties(functions_at_most_120_lines PROPERTIES LABELS unit TIMEOUT 120)
add_test(NAME function_lengths_refuses_a_long_function
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/function_lengths.py
                 ${CMAKE_CURRENT_SOURCE_DIR}/long_function_tree 3 --max 120)
set_tests_properties(function_lengths_refuses_a_long_function PROPERTIES LABELS unit TIMEOUT 120
  PASS_REGULAR_EXPRESSION "too long: common/long.cpp:6 is 125 lines [(]at most 120[)]")
