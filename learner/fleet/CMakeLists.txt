# srmt_learner: the learner process of the fleet (the learner loop over DDS, heartbeat, fleet
# metrics).
add_library(srmt_learner_process STATIC learner_process.cpp)
target_include_directories(srmt_learner_process PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_learner_process PUBLIC srmt_learner_dds srmt_trainer srmt_config srmt_fleet_member
                      PRIVATE srmt_transport nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt
                      srmt_warnings)
# The program as a function (LearnerCommand), so that tests run it with faults injected.
add_library(srmt_learner_command STATIC learner_command.cpp)
target_include_directories(srmt_learner_command PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_learner_command PUBLIC srmt_learner_process
                      PRIVATE srmt_learner_mpi srmt_config srmt_nn CLI11::CLI11 srmt_warnings)
add_executable(srmt_learner main.cpp)
target_link_libraries(srmt_learner PRIVATE srmt_learner_command srmt_warnings)
