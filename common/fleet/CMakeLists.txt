# What the fleet's processes (learner, actor) resolve alike before they join.
add_library(srmt_fleet_member STATIC fleet_member.cpp)
target_include_directories(srmt_fleet_member PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_fleet_member PUBLIC srmt_config srmt_transport PRIVATE srmt_warnings)
