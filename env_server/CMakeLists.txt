# The environment library: maps and their graph (map/), the POGEMA-compatible environment and
# the vectorised pool (env/), and the srmt_env command (cli/).
foreach(dir map env render eval benchmark cli dds)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt")
    add_subdirectory(${dir})
  endif()
endforeach()
