add_library(srmt_actor_core STATIC worker.cpp)
target_include_directories(srmt_actor_core PUBLIC ${PROJECT_SOURCE_DIR})
