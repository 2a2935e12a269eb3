# Always-on checks and small utilities shared by every module.
add_library(srmt_util STATIC check.cpp data_dir.cpp json_input.cpp numpy_random.cpp regular_file.cpp stop_signal.cpp)
target_include_directories(srmt_util PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_util PUBLIC fmt::fmt nlohmann_json::nlohmann_json PRIVATE srmt_warnings)
