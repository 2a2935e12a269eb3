# One test executable per module, each in its own sub-folder; labels: unit, integration,
# reference, learning, slow.
add_compile_definitions(SRMT_DATA_DIR="${SRMT_DATA_DIR}"
                        SRMT_TEST_ASSETS="${CMAKE_CURRENT_SOURCE_DIR}/assets")
foreach(dir layering util rollout eval benchmark env env_xcheck env_map nn model learner config checkpoint checkpoint_resume actor transport fleet monitor multihost decentralised security soak hostile paper_runs readme python)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt")
    add_subdirectory(${dir})
  endif()
endforeach()
