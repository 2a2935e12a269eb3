# Code shared by actor, learner and env_server, one library per sub-folder.
add_subdirectory(util)
foreach(dir safetensors nn model config checkpoint transport rollout fleet)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt")
    add_subdirectory(${dir})
  endif()
endforeach()
