# The srmt_model command: a thin main over the srmt_model_cli library. The executable's
# target is srmt_model_cmd (the library already owns the name srmt_model); the file is
# srmt_model.
add_library(srmt_model_cli STATIC commands.cpp bench.cpp)
target_link_libraries(srmt_model_cli PUBLIC srmt_model PRIVATE nlohmann_json::nlohmann_json
                      fmt::fmt srmt_warnings)
add_executable(srmt_model_cmd main.cpp)
set_target_properties(srmt_model_cmd PROPERTIES OUTPUT_NAME srmt_model)
target_link_libraries(srmt_model_cmd PRIVATE srmt_model_cli CLI11::CLI11 srmt_warnings)
