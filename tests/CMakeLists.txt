# Tests by kind: unit (in-process, pure libraries), integration (processes over DDS), fault
# (network namespaces, loss, crashes). Each kind has one folder per component. tests/support is
# the library they share (and the main() that makes a skipped test show as skipped), added from
# the top level because the benchmarks use it too; tests/fault registers its tests itself (one
# CTest entry per case of one binary) and uses the same library.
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
