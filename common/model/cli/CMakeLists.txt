# The srmt_model command: a thin main over the srmt_model_cli library.
add_library(srmt_model_cli STATIC commands.cpp bench.cpp)
target_link_libraries(srmt_model_cli PUBLIC srmt_model_core PRIVATE nlohmann_json::nlohmann_json
                      fmt::fmt srmt_warnings)
add_executable(srmt_model main.cpp)
target_link_libraries(srmt_model PRIVATE srmt_model_cli CLI11::CLI11 srmt_warnings)
