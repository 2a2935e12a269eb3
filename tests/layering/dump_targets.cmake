# Injected into a configure run (CMAKE_PROJECT_INCLUDE) by check_layering.py: once the whole
# tree is processed, writes every target of the project as one line
#   <name> \t <type> \t <source dir relative to the root> \t <linked targets, |-separated>
# into SRMT_LAYERING_DUMP. The links are LINK_LIBRARIES (what the target itself links, PUBLIC
# and PRIVATE) and INTERFACE_LINK_LIBRARIES.
function(srmt_layering_collect dir out)
  get_property(targets DIRECTORY "${dir}" PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subdirs DIRECTORY "${dir}" PROPERTY SUBDIRECTORIES)
  foreach(sub IN LISTS subdirs)
    srmt_layering_collect("${sub}" more)
    list(APPEND targets ${more})
  endforeach()
  set(${out} ${targets} PARENT_SCOPE)
endfunction()

function(srmt_layering_dump)
  srmt_layering_collect("${CMAKE_SOURCE_DIR}" targets)
  set(lines "")
  foreach(t IN LISTS targets)
    get_target_property(type ${t} TYPE)
    get_target_property(src ${t} SOURCE_DIR)
    file(RELATIVE_PATH rel "${CMAKE_SOURCE_DIR}" "${src}")
    set(links "")
    foreach(prop LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
      get_target_property(l ${t} ${prop})
      if(l)
        list(APPEND links ${l})
      endif()
    endforeach()
    string(REPLACE ";" "|" links "${links}")
    string(APPEND lines "${t}\t${type}\t${rel}\t${links}\n")
  endforeach()
  file(WRITE "${SRMT_LAYERING_DUMP}" "${lines}")
endfunction()

if(PROJECT_NAME STREQUAL CMAKE_PROJECT_NAME AND NOT SRMT_LAYERING_DEFERRED)
  set(SRMT_LAYERING_DEFERRED ON)
  cmake_language(DEFER DIRECTORY "${CMAKE_SOURCE_DIR}" CALL srmt_layering_dump)
endif()
