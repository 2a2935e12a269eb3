# DDS topic types: fastddsgen generates C++ from the IDL at build time into srmt_idl (never
# edited by hand). Only common/transport links this target.
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(FASTDDSGEN_EXECUTABLE fastddsgen REQUIRED)

set(SRMT_IDL_FILES weights trajectory metrics status decentralised)
set(SRMT_IDL_OUT "${CMAKE_CURRENT_BINARY_DIR}/generated/srmt_idl")
set(SRMT_IDL_SOURCES)
foreach(name ${SRMT_IDL_FILES})
  set(idl "${CMAKE_CURRENT_SOURCE_DIR}/${name}.idl")
  set(outputs "${SRMT_IDL_OUT}/${name}.h" "${SRMT_IDL_OUT}/${name}.cxx"
              "${SRMT_IDL_OUT}/${name}PubSubTypes.h" "${SRMT_IDL_OUT}/${name}PubSubTypes.cxx")
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND ${CMAKE_COMMAND} -E make_directory "${SRMT_IDL_OUT}"
    COMMAND ${FASTDDSGEN_EXECUTABLE} -replace -cs -d "${SRMT_IDL_OUT}" "${idl}"
    DEPENDS "${idl}"
    COMMENT "fastddsgen ${name}.idl"
    VERBATIM)
  list(APPEND SRMT_IDL_SOURCES "${SRMT_IDL_OUT}/${name}.cxx" "${SRMT_IDL_OUT}/${name}PubSubTypes.cxx")
endforeach()

add_library(srmt_idl STATIC ${SRMT_IDL_SOURCES})
# Generated code: include as "srmt_idl/weightsPubSubTypes.h"; its own warnings are not ours.
target_include_directories(srmt_idl PUBLIC "${CMAKE_CURRENT_BINARY_DIR}/generated")
target_compile_options(srmt_idl PRIVATE -w)
set_target_properties(srmt_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(srmt_idl PUBLIC fastrtps fastcdr)
