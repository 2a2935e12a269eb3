# safetensors reader/writer (checkpoints, model inputs and outputs).
add_library(srmt_safetensors STATIC safetensors.cpp)
target_include_directories(srmt_safetensors PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_safetensors PUBLIC srmt_util PRIVATE nlohmann_json::nlohmann_json
                      srmt_warnings)
