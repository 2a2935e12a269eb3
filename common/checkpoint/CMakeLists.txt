# Checkpoint building blocks: atomic file writes, CRC-32C, checksummed files and manifests.
add_library(srmt_checkpoint STATIC crc32c.cpp atomic_file.cpp checksummed_file.cpp manifest.cpp
            run_lock.cpp)
target_include_directories(srmt_checkpoint PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_checkpoint PRIVATE fmt::fmt nlohmann_json::nlohmann_json srmt_util srmt_warnings)
