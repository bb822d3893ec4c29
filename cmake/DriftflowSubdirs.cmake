# driftflow_add_subdirs(PARENT [EXCEPT name...])
#   Adds every PARENT/<name> that has a CMakeLists.txt, in name order, so a
#   new plugin, test or benchmark folder is found without being listed;
#   the EXCEPT names are left to the caller.
#   DRIFTFLOW_ONLY (a regex over folder names) narrows the set for working
#   on a few plugins at a time.
function(driftflow_add_subdirs parent)
  cmake_parse_arguments(ARG "" "" "EXCEPT" ${ARGN})
  file(GLOB dirs LIST_DIRECTORIES true "${parent}/*")
  list(SORT dirs)
  foreach(dir IN LISTS dirs)
    get_filename_component(dir_name "${dir}" NAME)
    if(dir_name IN_LIST ARG_EXCEPT)
      continue()
    endif()
    if(EXISTS "${dir}/CMakeLists.txt"
       AND (DRIFTFLOW_ONLY STREQUAL "" OR dir_name MATCHES "${DRIFTFLOW_ONLY}"))
      add_subdirectory("${dir}")
    endif()
  endforeach()
endfunction()
