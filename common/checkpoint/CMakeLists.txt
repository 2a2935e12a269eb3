# Checkpoint building blocks: atomic file writes, CRC-32C, checksummed files and manifests, and
# where a run folder's files are (run_folder_layout).
add_library(srmt_checkpoint STATIC crc32c.cpp atomic_file.cpp checksummed_file.cpp manifest.cpp
            run_lock.cpp run_folder_layout.cpp)
target_include_directories(srmt_checkpoint PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_checkpoint PRIVATE fmt::fmt nlohmann_json::nlohmann_json srmt_util srmt_warnings)
