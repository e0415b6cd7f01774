# Tests by kind: unit (in-process, pure libraries), integration (processes over DDS), fault
# (network namespaces, loss, crashes). Each kind has one folder per component.
foreach(kind unit integration fault security)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${kind})
    file(GLOB children LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/${kind}
         ${CMAKE_CURRENT_SOURCE_DIR}/${kind}/*)
    foreach(child IN LISTS children)
      if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${kind}/${child}/CMakeLists.txt)
        add_subdirectory(${kind}/${child})
      endif()
    endforeach()
  endif()
endforeach()
